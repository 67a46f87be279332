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
class QToolButton;

namespace ltlens::widgets {

// The searches as trees that grow step by step: each step's node is the parent of the candidates
// it evaluated, laid out left to right (depth = column). Boxes are coloured by wKL like the
// lattice; chosen moves are thick, expansion children dashed, extension steps orange; the best
// candidate has a star. A combo box in the top-left corner shows every start stacked or one.
//
// Long searches stay readable: by default each step's unchosen leaf candidates fold into one box
// (a click shows them), subtrees collapse from the context menu, the view follows the newest step
// at a readable scale, and an overview in the bottom-left corner shows the whole shape with the
// visible part framed (a click there moves the view).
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

    // Folding and following (both on by default); see the class comment.
    void setFoldUnchosen(bool fold);
    bool foldUnchosen() const { return m_foldUnchosen; }
    void setCollapsed(int start, int node, bool collapsed);
    void setOthersShown(int start, int node, bool shown);
    void setFollowNewest(bool follow);
    bool followNewest() const { return m_followNewest; }
    // The pixel size formula labels are drawn at in the current view.
    double formulaPixels() const;

    // Same meaning as LatticeView's, so both views can share one colour range.
    void setColourRange(double minLogWkl, double maxLogWkl);
    void setAutomaticColourRange();

    // For tests and tools.
    const SearchTree* tree(int start) const;
    int nodeCount() const;
    // Widget coordinates of a node, when its tree is shown.
    std::optional<QRectF> nodeRect(int start, int node) const;
    bool isHighlighted(int start, int node) const;
    std::optional<QRectF> foldRect(int start, int fold) const;
    // The overview's frame in widget coordinates, when it is shown (the trees do not fit).
    std::optional<QRectF> overviewRect() const;
    // Where a node appears in the overview.
    std::optional<QRectF> overviewNodeRect(int start, int node) const;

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
    void contextMenuEvent(QContextMenuEvent* event) override;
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
        bool fold = false; // node is then an index into the tree's folds
    };
    struct Overview {
        QRectF frame; // widget coordinates
        double scale; // overview pixels per scene unit
        QPointF offset;
    };

    Tree& treeFor(int start);
    // Builds the static texts of nodes [first, last) and measures them for the layout.
    void measureNodes(Tree& tree, size_t first, size_t last);
    void restack();
    void relayout();
    void placeControls();
    double readableScale() const;
    std::optional<QPointF> followedPoint() const;
    std::optional<Overview> overview(const QRect& area) const;
    void paintOverview(QPainter& painter, const Overview& o, const QRectF& visibleScene) const;
    void paintFold(QPainter& painter, const SearchTreeFold& fold, double scale) const;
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
    QToolButton* m_foldButton = nullptr;
    QToolButton* m_followButton = nullptr;
    bool m_foldUnchosen = true;
    bool m_followNewest = true;
    int m_newestStart = -1; // the start of the latest step
};

} // namespace ltlens::widgets
