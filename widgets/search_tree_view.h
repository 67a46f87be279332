#pragma once

#include "canonical_key_metatype.h"
#include "canvas_view.h"
#include "colormap.h"
#include "colour_legend.h"
#include "search/evaluation.h"
#include "search/local_search.h"
#include "search_tree.h"

#include <map>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include <QStaticText>

class QComboBox;

namespace ltlens::widgets {

// The searches as trees that grow step by step: each step's node is the parent of the candidates
// it evaluated, laid out left to right (depth = column). Boxes are coloured by wKL like the
// lattice; chosen moves are thick, expansion children dashed, extension steps orange; the best
// candidate has a star. A combo box in the top-left corner shows every start stacked or one.
//
// select() and setters never emit; clicks emit nodeSelected.
class SearchTreeView : public CanvasView {
    Q_OBJECT
public:
    static constexpr int kAllStarts = -1;

    explicit SearchTreeView(QWidget* parent = nullptr);
    ~SearchTreeView() override;

    void setNames(std::vector<std::string> predicateNames);
    void clear();
    // The step's node becomes the parent of `candidates` (the step's evaluations, in any order;
    // the node's own evaluation, when present, colours the parent).
    void addStep(int start, const search::StepRecord& step,
                 const std::vector<search::CandidateEvaluation>& candidates);
    // Emphasises a move explicitly (addStep already infers moves from consecutive steps).
    void setMove(int start, const logic::CanonicalKey& from, const logic::CanonicalKey& to);
    void setBest(int start, const logic::CanonicalKey& key);
    // Candidates not significantly worse than the run's best: a dashed frame on their nodes.
    void setPlausible(const std::vector<logic::CanonicalKey>& keys);

    void select(const logic::CanonicalKey& key);
    void clearSelection();
    std::optional<logic::CanonicalKey> selectedKey() const { return m_selected; }

    // kAllStarts stacks every tree (the default); otherwise only that start's tree is shown.
    void setCurrentStart(int start);
    int currentStart() const { return m_currentStart; }
    std::vector<int> starts() const;

    // Same meaning as LatticeView's, so both views can share one colour range.
    void setColourRange(double minLogWkl, double maxLogWkl);
    void setAutomaticColourRange();

    // For tests and tools.
    const SearchTree* tree(int start) const;
    int nodeCount() const;
    // Widget coordinates of a node, when its tree is shown.
    std::optional<QRectF> nodeRect(int start, int node) const;
    bool isHighlighted(int start, int node) const;

signals:
    void nodeSelected(ltlens::logic::CanonicalKey key);
    void currentStartChanged(int start);

protected:
    QRectF contentBounds() const override { return m_bounds; }
    QMargins overlayMargins() const override;
    void fitContent(ZoomPan& view, const QRectF& viewport) const override;
    double minScale() const override { return 0.03; }
    double maxScale() const override { return 8.0; }
    void paintContent(QPainter& painter, const QRect& area) override;
    void clickedAt(const QPointF& widgetPos) override;
    bool event(QEvent* event) override;
    void changeEvent(QEvent* event) override;

private:
    struct Tree {
        SearchTree tree;
        std::vector<QStaticText> eventually; // per node, laid out once
        std::vector<QStaticText> globally;
        std::vector<QStaticText> details;
        QStaticText title;
        QPointF origin; // where the tree's (0, 0) sits in the scene
        bool shown = false;
    };
    struct Hit {
        int start = 0;
        int node = -1;
    };

    Tree& treeFor(int start);
    // Builds the static texts of nodes [first, last) and measures them for the layout.
    void measureNodes(Tree& tree, size_t first, size_t last);
    void restack();
    std::optional<Hit> nodeAtWidget(const QPointF& widgetPos) const;
    QString tooltipFor(const Hit& hit) const;
    void rebuildLegend();
    void paintTree(QPainter& painter, const Tree& tree, const QRectF& visibleScene) const;

    std::vector<std::string> m_names;
    std::map<int, Tree> m_trees;
    int m_currentStart = kAllStarts;
    std::optional<logic::CanonicalKey> m_selected;
    std::unordered_set<logic::CanonicalKey, logic::CanonicalKeyHash> m_plausible;
    QRectF m_bounds;
    WklColourScale m_scale;
    SearchTree::Metrics m_metrics;
    std::vector<LegendEntry> m_legend;
    QComboBox* m_startChoice = nullptr;
};

} // namespace ltlens::widgets
