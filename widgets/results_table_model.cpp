#include "results_table_model.h"

#include "colormap.h"
#include "logic/printers.h"
#include "search/replicate_statistics.h"
#include "search/search_runner.h"
#include "util/proportion.h"

#include <algorithm>
#include <cmath>

#include <QBrush>
#include <QFont>

namespace ltlens::widgets {

ResultsTableModel::ResultsTableModel(QObject* parent)
    : QAbstractTableModel(parent)
{}

void ResultsTableModel::setNames(std::vector<std::string> names)
{
    beginResetModel();
    m_names = std::move(names);
    endResetModel();
}

void ResultsTableModel::setTarget(std::optional<logic::CanonicalKey> target)
{
    m_target = target;
    if (!m_rows.empty())
        emit dataChanged(index(0, 0), index(rowCount() - 1, ColumnCount - 1));
}

void ResultsTableModel::setNearTieTolerance(double tolerance)
{
    m_nearTieTolerance = tolerance;
    m_plausible.reset();
    if (!m_rows.empty())
        emit dataChanged(index(0, Plausible), index(rowCount() - 1, Plausible));
}

void ResultsTableModel::setRankByReplicateMean(bool byMean)
{
    if (m_rankByMean == byMean)
        return;
    m_rankByMean = byMean;
    if (!m_rows.empty())
        emit dataChanged(index(0, Rank), index(rowCount() - 1, Rank));
}

const search::PlausibleSet& ResultsTableModel::plausible() const
{
    if (!m_plausible)
        m_plausible = search::answerOf(m_rows, m_nearTieTolerance).plausible;
    return *m_plausible;
}

void ResultsTableModel::upsert(const search::CandidateEvaluation& e)
{
    m_plausible.reset();
    auto it = m_index.find(e.key);
    if (it != m_index.end()) {
        m_rows[static_cast<size_t>(it->second)] = e;
        emit dataChanged(index(it->second, 0), index(it->second, ColumnCount - 1));
        return;
    }
    const int row = rowCount();
    if (row == 0 && e.rankedByGap != m_byGap) {
        m_byGap = e.rankedByGap;
        emit headerDataChanged(Qt::Horizontal, Wkl, Wkl);
    }
    beginInsertRows({}, row, row);
    m_rows.push_back(e);
    m_index.emplace(e.key, row);
    endInsertRows();
    // Ranks and the plausible set may change.
    emit dataChanged(index(0, Rank), index(rowCount() - 1, Plausible));
}

void ResultsTableModel::clear()
{
    beginResetModel();
    m_rows.clear();
    m_index.clear();
    m_plausible.reset();
    endResetModel();
}

const search::CandidateEvaluation* ResultsTableModel::at(int row) const
{
    if (row < 0 || row >= rowCount())
        return nullptr;
    return &m_rows[static_cast<size_t>(row)];
}

std::optional<int> ResultsTableModel::rowOf(const logic::CanonicalKey& key) const
{
    auto it = m_index.find(key);
    if (it == m_index.end())
        return std::nullopt;
    return it->second;
}

int ResultsTableModel::rankOf(const logic::CanonicalKey& key) const
{
    const auto row = rowOf(key);
    if (!row)
        return 0;
    const auto& e = m_rows[static_cast<size_t>(*row)];
    if (!e.passedFilter)
        return 0;
    const auto score = [this](const search::CandidateEvaluation& c) {
        return m_rankByMean ? -search::replicateSummary(c).mean : c.utility;
    };
    const double own = score(e);
    int better = 0;
    for (const auto& o : m_rows)
        better += (o.passedFilter && score(o) > own) ? 1 : 0;
    return better + 1;
}

int ResultsTableModel::rowCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : static_cast<int>(m_rows.size());
}

int ResultsTableModel::columnCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : ColumnCount;
}

QString ResultsTableModel::replicatesText(const search::CandidateEvaluation& e) const
{
    const auto r = search::replicateSummary(e);
    if (!r.hasSpread())
        return QStringLiteral("–");
    return formatWkl(r.mean, 2) + QStringLiteral(" ± ") + formatWkl(r.standardError, 1) +
           QStringLiteral(" (%1)").arg(r.count);
}

QString ResultsTableModel::toolTip(const search::CandidateEvaluation& e, int column,
                                   bool target) const
{
    QString text =
        QString::fromStdString(e.spec) + (target ? tr("\n(the target's explanation)") : QString());
    if (column == Replicates && search::replicateSummary(e).hasSpread())
        text += tr("\nthe mean wKL of %1 replicates ± its standard error; the wKL column is the "
                   "kept replicate's")
                    .arg(e.replicateWkl.size());
    if (column == Plausible)
        text += plausible().rule == search::PlausibleRule::Replicates
                    ? tr("\nplausible: not significantly worse than the lowest mean wKL (Welch's t "
                         "on the replicates, Holm-corrected, alpha 0.05)")
                    : tr("\nplausible: within the near-tie band of the best wKL");
    if (column == Fidelity && !std::isnan(e.targetSatisfaction)) {
        text += tr("\nepisodes satisfying the formula: the target %1%, this policy %2%, a random "
                   "policy %3%")
                    .arg(100.0 * e.targetSatisfaction, 0, 'f', 1)
                    .arg(100.0 * e.goalProbability, 0, 'f', 1)
                    .arg(100.0 * e.uniformSatisfaction, 0, 'f', 1);
        if (e.fidelityEpisodes > 0) {
            const auto [lo, hi] = wilsonInterval(e.targetSatisfaction, e.fidelityEpisodes);
            text += tr("\n%1 episodes each; the target's 95% interval %2-%3%")
                        .arg(e.fidelityEpisodes)
                        .arg(100.0 * lo, 0, 'f', 1)
                        .arg(100.0 * hi, 0, 'f', 1);
        }
    }
    return text;
}

QVariant ResultsTableModel::data(const QModelIndex& index, int role) const
{
    if (!index.isValid())
        return {};
    const auto& e = m_rows[static_cast<size_t>(index.row())];
    const bool target = m_target && *m_target == e.key;
    switch (role) {
    case KeyRole:
        return QVariant::fromValue(QString::fromStdString(e.key.toHex()));
    case SortRole:
        switch (index.column()) {
        case Rank: {
            const int r = rankOf(e.key);
            return r == 0 ? 1e9 + e.rankedScore() : static_cast<double>(r);
        }
        case Formula:
            return QString::fromStdString(e.spec);
        case Wkl:
            return e.rankedScore();
        case Replicates:
            return search::replicateSummary(e).mean;
        case Plausible:
            return plausible().contains(e.key) ? 0 : 1;
        case Return:
            return e.expectedReturn;
        case Goal:
            return e.goalProbability;
        case Fidelity:
            return std::isnan(e.targetSatisfaction) ? -1.0 : e.targetSatisfaction;
        case Filter:
            return e.passedFilter ? 1 : 0;
        case Entropy:
            return e.entropy;
        case Seconds:
            return e.seconds;
        default:
            return {};
        }
    case Qt::DisplayRole:
        switch (index.column()) {
        case Rank: {
            const int r = rankOf(e.key);
            return r == 0 ? QStringLiteral("–") : QString::number(r);
        }
        case Formula:
            return QString::fromStdString(m_names.empty() ? e.spec
                                                          : logic::toUnicode(e.canonical, m_names));
        case Wkl:
            return formatWkl(e.rankedScore(), 3);
        case Replicates:
            return replicatesText(e);
        case Plausible:
            return plausible().contains(e.key) ? QStringLiteral("●") : QString();
        case Return:
            return formatMeasured(e.expectedReturn, 'f', 4);
        case Goal:
            return formatMeasured(e.goalProbability, 'f', 3);
        case Fidelity:
            return std::isnan(e.targetSatisfaction)
                       ? QStringLiteral("–")
                       : QString::number(100.0 * e.targetSatisfaction, 'f', 1) +
                             QStringLiteral("%");
        case Filter:
            return e.passedFilter ? tr("passed") : tr("filtered out");
        case Entropy:
            return QString::number(e.entropy, 'f', 3);
        case Seconds:
            return QString::number(e.seconds * 1e3, 'f', 1);
        default:
            return {};
        }
    case Qt::ToolTipRole:
        return toolTip(e, index.column(), target);
    case Qt::FontRole:
        if (target) {
            QFont f;
            f.setBold(true);
            return f;
        }
        return {};
    case Qt::ForegroundRole:
        if (!e.passedFilter)
            return QBrush(Qt::gray);
        return {};
    case Qt::TextAlignmentRole:
        return index.column() == Formula ? int(Qt::AlignLeft | Qt::AlignVCenter)
                                         : int(Qt::AlignRight | Qt::AlignVCenter);
    default:
        return {};
    }
}

QVariant ResultsTableModel::headerData(int section, Qt::Orientation orientation, int role) const
{
    if (orientation != Qt::Horizontal || role != Qt::DisplayRole)
        return QAbstractTableModel::headerData(section, orientation, role);
    switch (section) {
    case Rank:
        return tr("Rank");
    case Formula:
        return tr("Explanation");
    case Wkl:
        return m_byGap ? tr("Gap") : tr("wKL");
    case Return:
        return tr("Return");
    case Replicates:
        return tr("Mean ± s.e. (n)");
    case Plausible:
        return tr("Plausible");
    case Goal:
        return tr("P(goal)");
    case Fidelity:
        return tr("Target sat.");
    case Filter:
        return tr("Filter");
    case Entropy:
        return tr("Entropy");
    case Seconds:
        return tr("ms");
    default:
        return {};
    }
}

} // namespace ltlens::widgets
