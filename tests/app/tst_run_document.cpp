// The run document: reset, evaluations, steps and the selection reach subscribers in order, and
// a reset ends the selection.
#include "logic/parser.h"
#include "logic/space.h"
#include "run_document.h"

#include <QSignalSpy>
#include <QtTest>

using namespace ltlens;

class TestRunDocument : public QObject {
    Q_OBJECT
private slots:
    void subscribersSeeEveryChange()
    {
        gui::RunDocument doc;
        std::vector<std::string> events;
        connect(&doc, &gui::RunDocument::wasReset, this, [&](const gui::RunDocument::Frame& f) {
            events.push_back("reset " + std::to_string(f.names.size()));
        });
        connect(&doc, &gui::RunDocument::evaluationAdded, this,
                [&](const search::CandidateEvaluation& e) { events.push_back("eval " + e.spec); });
        connect(&doc, &gui::RunDocument::stepAdded, this,
                [&](int start, const search::StepRecord&,
                    const std::vector<search::CandidateEvaluation>& c) {
                    events.push_back("step " + std::to_string(start) + " " +
                                     std::to_string(c.size()));
                });
        connect(&doc, &gui::RunDocument::searchesCleared, this,
                [&] { events.push_back("cleared"); });
        connect(&doc, &gui::RunDocument::selectionChanged, this,
                [&](const logic::Explanation&) { events.push_back("select"); });

        const std::vector<std::string> names{"a", "b"};
        gui::RunDocument::Frame frame;
        frame.names = names;
        frame.space = std::make_shared<const logic::ExplanationSpace>(
            logic::SpaceOptions{2, true, false}, names);
        doc.reset(frame);
        QCOMPARE(doc.frame().names, names);
        search::CandidateEvaluation e;
        e.spec = "F(a) & G(b)";
        doc.addEvaluation(e);
        doc.addStep(1, {}, {e, e});
        const auto candidate =
            logic::parseExplanation("F(a) & G(b)", logic::PredicateSet::fromNames(names));
        doc.select(candidate);
        QVERIFY(doc.selectedKey().has_value());
        QCOMPARE(*doc.selectedKey(), logic::canonicalKey(candidate));
        doc.clearSearches();
        doc.reset(frame); // a new run: nothing is selected
        QVERIFY(!doc.selected().has_value());
        QCOMPARE(events, (std::vector<std::string>{"reset 2", "eval F(a) & G(b)", "step 1 2",
                                                   "select", "cleared", "reset 2"}));
    }
};

QTEST_MAIN(TestRunDocument)
#include "tst_run_document.moc"
