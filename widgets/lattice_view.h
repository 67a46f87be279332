#pragma once

#include "canonical_key_metatype.h"
#include "canvas_view.h"
#include "colormap.h"
#include "colour_legend.h"
#include "lattice_layout.h"
#include "logic/space.h"
#include "search/evaluation.h"

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <QColor>
#include <QStaticText>

namespace ltlens::widgets {

// Every canonical class of an explanation space as a square, laid out by LatticeLayout and
// coloured by wKL as evaluations arrive. Shows search paths, the target, the selected node and
// the neighbourhood of the hovered or selected node. Only a view: it evaluates nothing, and a
// frame costs a loop over the visible nodes.
//
// select() and setters never emit; clicks and find() emit nodeSelected.
class LatticeView : public CanvasView {
    Q_OBJECT
public:
    explicit LatticeView(QWidget* parent = nullptr);
    ~LatticeView() override;

    void setSpace(std::shared_ptr<const logic::ExplanationSpace> space);
    const logic::ExplanationSpace* space() const { return m_space.get(); }

    // Colours one node; cheap, so it may be called for every evaluation of a run.
    void setEvaluation(const search::CandidateEvaluation& evaluation);
    void clearEvaluations();
    // The nodes one search start stood on, in order.
    void setSearchPath(int start, const std::vector<logic::CanonicalKey>& path);
    void clearSearchPaths();
    void setTarget(std::optional<logic::CanonicalKey> target);
    // Candidates not significantly worse than the best, drawn with a dashed ring.
    void setPlausible(const std::vector<logic::CanonicalKey>& keys);

    void select(const logic::CanonicalKey& key);
    void clearSelection();
    std::optional<logic::CanonicalKey> selectedKey() const;
    // Selects the first class (in the space's order) whose reference-format or Unicode string
    // contains text, case-insensitively, brings it into view and emits nodeSelected.
    bool find(const QString& text);

    // Fixed colour range in log10(wKL); without it the range follows the evaluations.
    void setColourRange(double minLogWkl, double maxLogWkl);
    void setAutomaticColourRange();
    const WklColourScale& colourScale() const { return m_scale; }

    // For tests and tools.
    int nodeCount() const { return static_cast<int>(m_nodes.size()); }
    QRectF sceneBounds() const { return m_layout.bounds; }
    std::optional<QRectF> nodeSceneRect(const logic::CanonicalKey& key) const;
    // Where the node is drawn in widget coordinates, with the current zoom.
    std::optional<QRectF> nodeRect(const logic::CanonicalKey& key) const;
    // The node's fill colour: grey until evaluated.
    std::optional<QColor> nodeColour(const logic::CanonicalKey& key) const;
    const LatticeLayout& layout() const { return m_layout; }

signals:
    void nodeSelected(ltlens::logic::CanonicalKey key);
    void nodeHovered(ltlens::logic::CanonicalKey key);
    void hoverCleared();

protected:
    QRectF contentBounds() const override { return m_layout.bounds; }
    QMargins overlayMargins() const override;
    double maxFitScale() const override { return 60.0; }
    double minScale() const override { return 0.5; }
    double maxScale() const override { return 600.0; }
    void paintContent(QPainter& painter, const QRect& area) override;
    void clickedAt(const QPointF& widgetPos) override;
    void hoveredAt(const QPointF& widgetPos) override;
    void hoverLeft() override;
    bool event(QEvent* event) override;
    void changeEvent(QEvent* event) override;

private:
    struct Node {
        bool evaluated = false;
        bool passedFilter = false;
        double wkl = 0.0;
        double expectedReturn = 0.0;
        QColor colour;
    };
    // Built on first use: text is needed only for labels, tooltips and find().
    struct NodeText {
        QString unicode;
        QString reference;
        std::vector<QStaticText> label; // lines, built when the node is first labelled
        double labelWidth = 0.0;
        double labelHeight = 0.0;
    };

    int indexOf(const logic::CanonicalKey& key) const;
    void refreshColours() const;
    const NodeText& textOf(int node) const;
    const NodeText& labelOf(int node) const;
    const std::vector<int>& neighboursOf(int node) const;
    int nodeAtWidget(const QPointF& widgetPos) const;
    QString tooltipFor(int node) const;
    void rebuildLegend();
    void rebuildBlockLabels();

    void paintBlocks(QPainter& painter, const QRectF& visibleScene) const;
    void paintNodes(QPainter& painter, const QRectF& visibleScene) const;
    void paintNeighbourEdges(QPainter& painter) const;
    void paintSearchPaths(QPainter& painter) const;
    void paintMarkers(QPainter& painter) const;
    void paintLabels(QPainter& painter, const QRectF& visibleScene) const;
    void paintStatus(QPainter& painter, const QRect& area) const;

    std::shared_ptr<const logic::ExplanationSpace> m_space;
    LatticeLayout m_layout;
    mutable std::vector<Node> m_nodes;
    mutable std::vector<std::unique_ptr<NodeText>> m_text;
    mutable std::vector<std::vector<int>> m_neighbours;
    mutable std::vector<bool> m_neighboursKnown;
    // A block's label on one line, and broken into two for narrow blocks.
    struct BlockLabel {
        QStaticText oneLine;
        double oneLineWidth = 0.0;
        std::array<QStaticText, 2> twoLines;
        double twoLinesWidth = 0.0; // 0: no place to break
    };
    std::vector<BlockLabel> m_blockLabels;
    double m_blockLineHeight = 0.0;
    std::vector<std::string> m_labelNames; // names without a shared "psi_" prefix, for node labels
    WklColourScale m_scale;
    mutable int m_colourRevision = -1;
    mutable QColor m_greyFor;                // palette grey the node colours were computed with
    std::map<int, std::vector<int>> m_paths; // start -> node indices
    std::optional<int> m_target;
    std::vector<int> m_plausible;
    std::optional<int> m_selected;
    std::optional<int> m_hovered;
    int m_evaluatedCount = 0;
    std::vector<LegendEntry> m_legend;
    mutable QString m_status;
    mutable bool m_statusDirty = true;
    mutable std::vector<QLineF> m_lineBuffer; // reused every frame
    mutable std::vector<QPointF> m_pointBuffer;
};

} // namespace ltlens::widgets
