#pragma once

#include "logic/explanation.h"
#include "search/evaluation.h"
#include "search/local_search.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <QPainterPath>
#include <QRectF>
#include <QString>

namespace ltlens::widgets {

// One node of a search tree: a candidate as one step of one start saw it. A class that a search
// meets again becomes another node, so a tree may repeat formulas.
struct SearchTreeNode {
    logic::CanonicalKey key;
    int parent = -1;
    int depth = 0;
    // The step kind that made this node a child: its neighbourhood, expansion set or extension.
    search::StepKind via = search::StepKind::Neighbourhood;
    bool evaluated = false;
    bool passedFilter = false;
    double wkl = 0.0;
    double expectedReturn = 0.0;
    bool chosen = false; // the edge from the parent is part of the path the search took
    bool best = false;
    std::vector<int> children;
    QString formula;    // Unicode
    QString eventually; // the formula's two lines in a box: ◇(...) and ∧ □(...)
    QString globally;
    QString detail;         // "wKL 3.21e-02", marked when filtered out
    double textWidth = 0.0; // set by the view, which knows the font
    // Folding state, kept across layouts.
    bool collapsed = false;   // its descendants are hidden
    bool othersShown = false; // its unchosen leaf children are shown rather than folded
    // Set by layout(): hidden nodes (folded or below a collapsed node) have no box.
    bool visible = true;
    int hiddenBelow = 0; // descendants hidden by collapsing this node
    QRectF box;          // in the tree's own coordinates, set by layout()
};

// Several unchosen leaf children of one parent shown as one box, so that a step's neighbourhood
// takes one row instead of one per candidate.
struct SearchTreeFold {
    int parent = -1;
    std::vector<int> members;
    double bestScore = 0.0; // the lowest score among the members that passed the filter
    bool anyPassed = false;
    QRectF box;
};

// The tree of one search start, grown step by step from StepRecords.
//
// Each step's node becomes (or is found as) the parent of its candidates:
//  * the first step creates the root;
//  * an expansion step reuses the node the previous step expanded;
//  * a neighbourhood step is the search standing on a child of the previous step's node (or a
//    grandchild, after an extension moved it): that child becomes the parent and the edges from
//    the previous position down to it are marked as chosen;
//  * an extension step explores a child of the node the search stands on.
// When none of these matches (a caller skipped steps), the most recent node of that class is
// used, and failing that the step starts a new root.
class SearchTree {
public:
    struct Metrics {
        double boxHeight = 48.0;
        double rowGap = 6.0;
        double columnGap = 44.0;
        double padding = 8.0; // inside a box, left and right of the text
        double rootGap = 24.0;
        double foldWidth = 150.0; // the least width of a column with a fold
    };

    explicit SearchTree(int start = 0)
        : m_start(start)
    {}

    int start() const { return m_start; }
    const std::vector<SearchTreeNode>& nodes() const { return m_nodes; }
    std::vector<SearchTreeNode>& nodes() { return m_nodes; }
    const std::vector<int>& roots() const { return m_roots; }

    // Adds the step's candidates (all but the node itself) as children; returns the parent's
    // index. `candidates` are the step's evaluations; the node's own one updates the parent.
    int addStep(const search::StepRecord& step,
                const std::vector<search::CandidateEvaluation>& candidates,
                const std::vector<std::string>& names);
    // Marks the edges from the newest node of `from` down to its child or grandchild `to`.
    bool markMove(const logic::CanonicalKey& from, const logic::CanonicalKey& to);
    // Flags every node of the class; clears the flag elsewhere.
    void markBest(const logic::CanonicalKey& key);

    // Folding: with foldUnchosen, each parent's leaf children that the search did not move to
    // (and that are not the best or kept) become one SearchTreeFold, unless the parent shows its
    // others. A collapsed node hides everything below it.
    // Starts folding afresh: no node collapsed, no parent showing its others.
    void resetFolding(bool foldUnchosen);
    bool foldUnchosen() const { return m_foldUnchosen; }
    void setCollapsed(int node, bool collapsed);
    void setOthersShown(int node, bool shown);
    // Nodes that stay visible although they would be folded, such as the selected class.
    using KeepVisible = std::function<bool(const SearchTreeNode&)>;
    void setKeepVisible(KeepVisible keep) { m_keep = std::move(keep); }
    const std::vector<SearchTreeFold>& folds() const { return m_folds; }
    int visibleCount() const;
    // The node the latest step evaluated around: what a view that follows the search shows.
    int newestParent() const { return m_lastParent; }

    // Tidy layout, left to right: depth gives the column, leaves are stacked top to bottom, and a
    // parent shares the row of its first child, the chosen move first. So the path a search took
    // runs along the top row of its subtree and the tree's root sits at the top left, where a
    // fitted view starts reading. A fold takes the row below its parent's first child.
    // Boxes start at (0, 0).
    void layout(const Metrics& metrics);
    QRectF bounds() const { return m_bounds; }
    // Edge curves from the last layout, by the kind of step that added the child and by whether
    // the search moved along them.
    const QPainterPath& edges(search::StepKind kind, bool chosen) const
    {
        return (chosen ? m_chosenEdges : m_edges)[static_cast<size_t>(kind)];
    }
    // Edges from parents to their folds.
    const QPainterPath& foldEdges() const { return m_foldEdges; }

private:
    int findParent(const search::StepRecord& step, const logic::CanonicalKey& key);
    int childWithKey(int node, const logic::CanonicalKey& key) const;
    int newestWithKey(const logic::CanonicalKey& key) const;
    void markPathTo(int node, int ancestor);
    int addNode(const logic::CanonicalKey& key, int parent, search::StepKind via,
                const QString& formula);
    static void setEvaluation(SearchTreeNode& node, const search::CandidateEvaluation& evaluation);
    bool folds(const SearchTreeNode& parent, const SearchTreeNode& child) const;
    int countBelow(int node) const;
    void buildEdges();

    int m_start = 0;
    std::vector<SearchTreeNode> m_nodes;
    std::vector<int> m_roots;
    int m_lastParent = -1; // the node the previous step evaluated around
    int m_position = -1;   // the node the search stands on (the latest neighbourhood step)
    bool m_foldUnchosen = false;
    KeepVisible m_keep;
    std::vector<SearchTreeFold> m_folds;
    QRectF m_bounds;
    std::array<QPainterPath, 3> m_edges;
    std::array<QPainterPath, 3> m_chosenEdges;
    QPainterPath m_foldEdges;
};

} // namespace ltlens::widgets
