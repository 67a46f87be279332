// Repaint costs of the lattice and search-tree views, rendered offscreen into a QImage.
// `bench_widgets --screenshots DIR` instead writes the documentation's screenshots into DIR.
#include "fake_landscape.h"
#include "lattice_view.h"
#include "search_tree_view.h"

#include <cstring>
#include <iostream>
#include <memory>

#include <QApplication>
#include <QDir>
#include <QImage>
#include <QPainter>

#include <benchmark/benchmark.h>

using namespace ltlens;

namespace {

std::shared_ptr<const logic::ExplanationSpace> ctfSpace(int predicates)
{
    std::vector<std::string> names = fake::ctfNames();
    while (static_cast<int>(names.size()) < predicates)
        names.push_back("psi_extra" + std::to_string(names.size()));
    names.resize(static_cast<size_t>(predicates));
    return std::make_shared<logic::ExplanationSpace>(logic::SpaceOptions{predicates, true, false},
                                                     names);
}

logic::Explanation targetFor(int predicates)
{
    if (predicates == 4)
        return fake::ctfTarget();
    logic::Explanation e(predicates);
    e.setPart(0, logic::Part::F);
    for (int i = 1; i < predicates; ++i)
        e.setPart(i, logic::Part::G);
    return e;
}

// Starts spread over the space, always the same ones.
std::vector<int> startClasses(const logic::ExplanationSpace& space, int count)
{
    std::vector<int> out;
    for (int k = 0; k < count; ++k)
        out.push_back(static_cast<int>((static_cast<long>(k) * 397 + 101) % space.classCount()));
    return out;
}

void fillLattice(widgets::LatticeView& view, int predicates, const fake::RecordedSearch* searches)
{
    auto space = ctfSpace(predicates);
    const fake::Landscape landscape(space->names(), targetFor(predicates));
    view.setSpace(space);
    for (const auto& cls : space->classes())
        view.setEvaluation(landscape.evaluate(cls.canonical));
    view.setTarget(logic::canonicalKey(targetFor(predicates)));
    if (searches) {
        for (const auto& trace : searches->traces) {
            std::vector<logic::CanonicalKey> path;
            for (const auto& e : trace.path)
                path.push_back(logic::canonicalKey(e));
            view.setSearchPath(trace.start, path);
        }
    }
}

void fillTree(widgets::SearchTreeView& view, const fake::RecordedSearch& searches)
{
    view.setNames(fake::ctfNames());
    for (const auto& step : searches.steps)
        view.addStep(step.start, step.step, step.candidates);
    for (const auto& trace : searches.traces)
        if (trace.best)
            view.setBest(trace.start, *trace.best);
}

fake::RecordedSearch ctfSearches(int starts)
{
    auto space = ctfSpace(4);
    const fake::Landscape landscape(space->names(), fake::ctfTarget());
    return fake::recordSearches(*space, landscape, startClasses(*space, starts));
}

void BM_LatticeRepaint(benchmark::State& state)
{
    const int predicates = static_cast<int>(state.range(0));
    const bool zoomedIn = state.range(1) != 0;
    widgets::LatticeView view;
    view.resize(900, 700);
    fillLattice(view, predicates, nullptr);
    view.select(view.space()->classes()[7].key); // neighbour edges are part of a frame
    if (zoomedIn)
        view.zoomBy(8.0, QPointF(200, 200)); // node labels on
    QImage image(view.size(), QImage::Format_ARGB32_Premultiplied);
    for (auto _ : state) {
        view.render(&image);
        benchmark::DoNotOptimize(image.constBits());
    }
    state.counters["nodes"] = view.nodeCount();
}
BENCHMARK(BM_LatticeRepaint)
    ->ArgNames({"N", "zoomed"})
    ->Args({4, 0})
    ->Args({4, 1})
    ->Args({5, 0})
    ->Unit(benchmark::kMillisecond);

void BM_LatticeSetEvaluation(benchmark::State& state)
{
    widgets::LatticeView view;
    auto space = ctfSpace(4);
    view.setSpace(space);
    const fake::Landscape landscape(space->names(), fake::ctfTarget());
    std::vector<search::CandidateEvaluation> evaluations;
    for (const auto& cls : space->classes())
        evaluations.push_back(landscape.evaluate(cls.canonical));
    size_t k = 0;
    for (auto _ : state)
        view.setEvaluation(evaluations[k++ % evaluations.size()]);
}
BENCHMARK(BM_LatticeSetEvaluation);

void BM_TreeRepaint(benchmark::State& state)
{
    const auto searches = ctfSearches(static_cast<int>(state.range(0)));
    widgets::SearchTreeView view;
    view.resize(1000, 700);
    fillTree(view, searches);
    QImage image(view.size(), QImage::Format_ARGB32_Premultiplied);
    for (auto _ : state) {
        view.render(&image);
        benchmark::DoNotOptimize(image.constBits());
    }
    state.counters["nodes"] = view.nodeCount();
}
BENCHMARK(BM_TreeRepaint)->ArgName("starts")->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_TreeBuild(benchmark::State& state)
{
    const auto searches = ctfSearches(3);
    for (auto _ : state) {
        widgets::SearchTreeView view;
        fillTree(view, searches);
        benchmark::DoNotOptimize(view.nodeCount());
    }
    state.counters["steps"] = static_cast<double>(searches.steps.size());
}
BENCHMARK(BM_TreeBuild)->Unit(benchmark::kMillisecond);

int writeScreenshots(const QString& directory)
{
    QDir().mkpath(directory);
    const auto searches = ctfSearches(3);

    widgets::LatticeView lattice;
    lattice.resize(1100, 760);
    fillLattice(lattice, 4, &searches);
    if (searches.traces.front().best)
        lattice.select(*searches.traces.front().best);
    lattice.show();
    bool ok = lattice.grab().save(directory + "/lattice_view.png");
    lattice.zoomBy(7.0, QPointF(300, 200));
    ok = lattice.grab().save(directory + "/lattice_view_zoomed.png") && ok;

    widgets::SearchTreeView tree;
    tree.resize(1100, 760);
    fillTree(tree, searches);
    if (searches.traces.front().best)
        tree.select(*searches.traces.front().best);
    tree.show();
    ok = tree.grab().save(directory + "/search_tree_view.png") && ok;
    tree.setCurrentStart(0);
    ok = tree.grab().save(directory + "/search_tree_view_start1.png") && ok;
    std::cout << "steps " << searches.steps.size() << ", tree nodes " << tree.nodeCount() << "\n";
    return ok ? 0 : 1;
}

} // namespace

int main(int argc, char** argv)
{
    // Before QApplication: the benchmarks must run without a display.
    qputenv("QT_QPA_PLATFORM", "offscreen");
    QApplication app(argc, argv);
    for (int i = 1; i + 1 < argc; ++i)
        if (std::strcmp(argv[i], "--screenshots") == 0)
            return writeScreenshots(QString::fromLocal8Bit(argv[i + 1]));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
