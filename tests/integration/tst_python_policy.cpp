// Policies written in Python with Debian's python3-torch and tools/export_pytorch_policy.py load
// in ltlens and give the same outputs as in Python; the helper's command line works and refuses
// a mismatched actor; ltlens-cli accepts such a policy as a target.
#include "learn/rl/learner.h"
#include "policy/policy_file.h"
#include "support/run_cli.h"
#include "support/toy_tasks.h"
#include "util/errors.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using policy::ObservationBatch;
using policy::TorchScriptPolicy;

namespace {

// Debian's interpreter: a python3 earlier on PATH may not have Debian's torch.
const char* const kPython = "/usr/bin/python3";
const char* const kTools = LTLENS_SOURCE_DIR "/tools";

// Builds the modules with a fixed seed, saves them through the helper and records what Python
// computes for a batch of observations.
const char* const kScript = R"PY(
import json, sys, torch
sys.path.insert(0, sys.argv[1])
import export_pytorch_policy as ex
out = sys.argv[2]
torch.manual_seed(0)
net = torch.nn.Sequential(torch.nn.Linear(5, 16), torch.nn.Tanh(), torch.nn.Linear(16, 5))
d = ex.discrete(net, "ctf", 5, 5, "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)")
ex.save(d, out + "/discrete.pt", "torchscript")
ex.save(d, out + "/discrete.ltp")
mean = torch.nn.Sequential(torch.nn.Linear(3, 8), torch.nn.ReLU(), torch.nn.Linear(8, 2))
g1 = ex.gaussian(mean, torch.tensor([-0.5, 0.3]), "toy", 3, 2, squash=False)
g2 = ex.gaussian(mean, torch.nn.Linear(3, 2), "toy", 3, 2, squash=True)
ex.save(g1, out + "/gaussian_const.pt", "torchscript")
ex.save(g2, out + "/gaussian_net.pt", "torchscript")
ex.save(g1, out + "/gaussian_const.ltp")
shared = torch.nn.Sequential(torch.nn.Linear(3, 8), torch.nn.Tanh())
g3 = ex.gaussian(torch.nn.Sequential(shared, torch.nn.Linear(8, 2)), torch.nn.Sequential(shared, torch.nn.Linear(8, 2)), "toy", 3, 2, squash=True)
ex.save(g3, out + "/gaussian_shared.ltp")
torch.save(net, out + "/actor.pth")
obs5 = torch.rand(7, 5)
obs3 = torch.randn(7, 3)
with torch.no_grad():
    lp = torch.log_softmax(d(obs5).double(), 1)
    m1, s1 = g1(obs3)
    m2, s2 = g2(obs3)
    m3, s3 = g3(obs3)
rows = lambda t: t.double().tolist()
json.dump({"obs5": rows(obs5), "obs3": rows(obs3), "logp": rows(lp), "mean1": rows(m1), "logstd1": rows(s1),
           "mean2": rows(m2), "logstd2": rows(s2), "mean3": rows(m3), "logstd3": rows(s3)}, open(out + "/expected.json", "w"))
)PY";

ObservationBatch batch(const QJsonArray& rows)
{
    ObservationBatch b(rows.size(), rows[0].toArray().size());
    for (int i = 0; i < rows.size(); ++i)
        for (int j = 0; j < rows[i].toArray().size(); ++j)
            b(i, j) = static_cast<float>(rows[i].toArray()[j].toDouble());
    return b;
}

double maxDifference(const Eigen::MatrixXd& m, const QJsonArray& rows)
{
    double worst = 0.0;
    if (m.rows() != rows.size())
        return 1e300;
    for (int i = 0; i < rows.size(); ++i)
        for (int j = 0; j < rows[i].toArray().size(); ++j)
            worst = std::max(worst, std::abs(m(i, j) - rows[i].toArray()[j].toDouble()));
    return worst;
}

struct Run {
    int code;
    QString out;
};

Run python(const QStringList& args)
{
    QProcess p;
    p.setProcessChannelMode(QProcess::MergedChannels);
    p.start(kPython, args);
    p.waitForFinished(120000);
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2,
            QString::fromUtf8(p.readAll())};
}

// A few hundred PPO steps: enough to write a policy file, not to learn anything.
learn::PpoConfig tinyPpo()
{
    learn::PpoConfig c;
    c.steps = 512;
    c.envs = 4;
    c.rolloutSteps = 64;
    c.minibatch = 128;
    c.hidden = {16, 16};
    return c;
}

} // namespace

class TestPythonPolicy : public QObject {
    Q_OBJECT

    QTemporaryDir m_dir;
    QJsonObject m_expected;

    QString path(const QString& name) const { return m_dir.filePath(name); }

private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        QFile script(path("make.py"));
        QVERIFY(script.open(QIODevice::WriteOnly));
        script.write(kScript);
        script.close();
        const Run r = python({path("make.py"), kTools, m_dir.path()});
        QVERIFY2(r.code == 0, qPrintable("python3 (tools/setup installs python3-torch): " + r.out));
        QFile expected(path("expected.json"));
        QVERIFY(expected.open(QIODevice::ReadOnly));
        m_expected = QJsonDocument::fromJson(expected.readAll()).object();
    }

    void discretePolicyGivesPythonsOutputs()
    {
        const auto p = TorchScriptPolicy::load(path("discrete.pt").toStdString());
        QCOMPARE(p.info().env, std::string("ctf"));
        QCOMPARE(p.info().obsDim, 5);
        QCOMPARE(p.info().actionDim, 5);
        QVERIFY(p.info().actionKind == policy::ActionKind::Discrete);
        QVERIFY(p.info().spec.has_value());
        const double diff = maxDifference(p.logProbabilities(batch(m_expected["obs5"].toArray())),
                                          m_expected["logp"].toArray());
        QVERIFY2(diff <= 1e-12, qPrintable(QString::number(diff)));
    }

    void gaussianPoliciesGivePythonsOutputs()
    {
        const auto obs = batch(m_expected["obs3"].toArray());
        const auto constant = TorchScriptPolicy::load(path("gaussian_const.pt").toStdString());
        QVERIFY(!constant.info().squash);
        const auto a = constant.gaussian(obs);
        QVERIFY(maxDifference(a.mean, m_expected["mean1"].toArray()) <= 1e-12);
        QVERIFY(maxDifference(a.logStd, m_expected["logstd1"].toArray()) <= 1e-12);
        const auto net = TorchScriptPolicy::load(path("gaussian_net.pt").toStdString());
        QVERIFY(net.info().squash);
        const auto b = net.gaussian(obs);
        QVERIFY(maxDifference(b.mean, m_expected["mean2"].toArray()) <= 1e-12);
        QVERIFY(maxDifference(b.logStd, m_expected["logstd2"].toArray()) <= 1e-12);
    }

    // The weights-only files hold no code: ltlens computes the MLP in float32, as PyTorch does.
    void weightsOnlyFilesGivePythonsOutputs()
    {
        const auto d = TorchScriptPolicy::load(path("discrete.ltp").toStdString());
        QVERIFY(d.isWeightsOnly());
        QVERIFY(d.info().spec.has_value());
        const double diff = maxDifference(d.logProbabilities(batch(m_expected["obs5"].toArray())),
                                          m_expected["logp"].toArray());
        QVERIFY2(diff <= 1e-5, qPrintable(QString::number(diff)));
        const auto obs = batch(m_expected["obs3"].toArray());
        const auto constant = TorchScriptPolicy::load(path("gaussian_const.ltp").toStdString());
        const auto a = constant.gaussian(obs);
        QVERIFY(maxDifference(a.mean, m_expected["mean1"].toArray()) <= 1e-5);
        QVERIFY(maxDifference(a.logStd, m_expected["logstd1"].toArray()) <= 1e-6);
        // A log-std head that shares the mean's hidden layers becomes one MLP with both outputs.
        const auto shared = TorchScriptPolicy::load(path("gaussian_shared.ltp").toStdString());
        QVERIFY(shared.info().squash);
        const auto b = shared.gaussian(obs);
        QVERIFY(maxDifference(b.mean, m_expected["mean3"].toArray()) <= 1e-5);
        QVERIFY(maxDifference(b.logStd, m_expected["logstd3"].toArray()) <= 1e-5);
    }

    // An actor the weights-only format cannot describe is refused with one line naming the file.
    void notAnMlpNeedsTorchScript()
    {
        const Run r = python(
            {"-c", "import sys, torch; sys.path.insert(0, '" + QString(kTools) +
                       "'); import export_pytorch_policy as ex; "
                       "torch.save(torch.nn.Sequential(torch.nn.Linear(5, 4), torch.nn.GELU(), "
                       "torch.nn.Linear(4, 5)), '" +
                       path("gelu.pth") + "')"});
        QVERIFY2(r.code == 0, qPrintable(r.out));
        const Run refused =
            python({QString(kTools) + "/export_pytorch_policy.py", "--module", path("gelu.pth"),
                    "--kind", "discrete", "--env", "ctf", "--obs-dim", "5", "--action-dim", "5",
                    "--out", path("gelu.ltp")});
        QVERIFY(refused.code != 0);
        QVERIFY2(refused.out.contains("cannot write the weights-only format (layer 1 is GELU"),
                 qPrintable(refused.out));
        QVERIFY(!QFile::exists(path("gelu.ltp")));
    }

    void commandLineWrapsASavedModule()
    {
        const Run ok = python({QString(kTools) + "/export_pytorch_policy.py", "--module",
                               path("actor.pth"), "--kind", "discrete", "--env", "ctf", "--obs-dim",
                               "5", "--action-dim", "5", "--out", path("from_cli.ltp")});
        QVERIFY2(ok.code == 0, qPrintable(ok.out));
        QVERIFY(ok.out.contains("(weights): discrete policy for 'ctf'"));
        const auto p = TorchScriptPolicy::load(path("from_cli.ltp").toStdString());
        QVERIFY(p.isWeightsOnly());
        const double diff = maxDifference(p.logProbabilities(batch(m_expected["obs5"].toArray())),
                                          m_expected["logp"].toArray());
        QVERIFY2(diff <= 1e-5, qPrintable(QString::number(diff)));
        const Run script =
            python({QString(kTools) + "/export_pytorch_policy.py", "--module", path("actor.pth"),
                    "--kind", "discrete", "--env", "ctf", "--obs-dim", "5", "--action-dim", "5",
                    "--format", "torchscript", "--out", path("from_cli.pt")});
        QVERIFY2(script.code == 0, qPrintable(script.out));
        const auto t = TorchScriptPolicy::load(path("from_cli.pt").toStdString());
        QVERIFY(!t.isWeightsOnly());
        QVERIFY(maxDifference(t.logProbabilities(batch(m_expected["obs5"].toArray())),
                              m_expected["logp"].toArray()) <= 1e-12);

        const Run bad = python({QString(kTools) + "/export_pytorch_policy.py", "--module",
                                path("actor.pth"), "--kind", "discrete", "--env", "ctf",
                                "--obs-dim", "5", "--action-dim", "4", "--out", path("bad.pt")});
        QVERIFY(bad.code != 0);
        QVERIFY2(bad.out.contains("expected (2, 4)"), qPrintable(bad.out));
        QVERIFY(!QFile::exists(path("bad.pt")));
    }

    void pythonLoadsWhatLtlensTrains()
    {
        learn::PpoConfig c = tinyPpo();
        c.normalizeObservations = true;
        const auto trained = learn::makePpoLearner(c, 0.95)->train(testing::ReachTask(), 1).network;
        trained->save(path("ltlens_ppo.pt").toStdString(), "F(a) & G(b)",
                      TorchScriptPolicy::Format::TorchScript);
        const Run r = python(
            {"-c", "import torch, json; m = torch.jit.load('" + path("ltlens_ppo.pt") +
                       "'); mean, ls = m(torch.tensor([[0.0], [0.5], [-3.0]])); "
                       "print(json.dumps([m.ltlens_env, m.action_kind, m.spec, bool(m.squash), "
                       "mean.double().tolist(), ls.double().tolist()]))"});
        QVERIFY2(r.code == 0, qPrintable(r.out));
        const auto got = QJsonDocument::fromJson(r.out.toUtf8()).array();
        QCOMPARE(got[0].toString(), QString("reach"));
        QCOMPARE(got[1].toString(), QString("gaussian"));
        QCOMPARE(got[2].toString(), QString("F(a) & G(b)"));
        QCOMPARE(got[3].toBool(), false);
        ObservationBatch obs(3, 1);
        obs << 0.0f, 0.5f, -3.0f;
        const auto g = trained->gaussian(obs);
        QVERIFY(maxDifference(g.mean, got[4].toArray()) <= 1e-12);
        QVERIFY(maxDifference(g.logStd, got[5].toArray()) <= 1e-12);
    }

    // A policy trained on input features carries them as TorchScript: Python computes them too.
    void pythonRunsTheInputFeaturesOfWhatLtlensTrains()
    {
        learn::PpoConfig c = tinyPpo();
        c.features = "onehot";
        const auto trained = learn::makePpoLearner(c, 0.95)->train(testing::ChainTask(), 1).network;
        trained->save(path("ltlens_onehot.pt").toStdString(),
                      TorchScriptPolicy::Format::TorchScript);
        const Run r =
            python({"-c", "import torch, json; m = torch.jit.load('" + path("ltlens_onehot.pt") +
                              "'); x = torch.tensor([[0.0], [0.4], [1.0]]); "
                              "print(json.dumps([m.ltlens_features, int(m.obs_dim), "
                              "m.features(x).double().tolist(), "
                              "torch.log_softmax(m(x), 1).double().tolist()]))"});
        QVERIFY2(r.code == 0, qPrintable(r.out));
        const auto got = QJsonDocument::fromJson(r.out.toUtf8()).array();
        QCOMPARE(got[0].toString(), QString("onehot"));
        QCOMPARE(got[1].toInt(), 1);
        const auto features = got[2].toArray();
        QCOMPARE(features[1].toArray()[2].toDouble(), 1.0); // 0.4 is cell 2 of 0..5
        QCOMPARE(features[1].toArray()[1].toDouble(), 0.0);
        ObservationBatch obs(3, 1);
        obs << 0.0f, 0.4f, 1.0f;
        QVERIFY(maxDifference(trained->logProbabilities(obs), got[3].toArray()) <= 1e-6);
    }

    void cliAcceptsAPythonTarget()
    {
        const auto r = testing::runCli(
            {"evaluate", LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json", "--spec",
             "F(psi_ba_rf) & G(!psi_ba_ra)", "--policy", path("discrete.pt"), "--json"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const auto doc = QJsonDocument::fromJson(r.out.toUtf8()).object();
        QVERIFY(doc.contains("wkl"));
        QVERIFY(std::isfinite(doc["wkl"].toDouble()));
        // A policy for another environment is refused with a message naming the file.
        const auto wrong = testing::runCli(
            {"evaluate", LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json", "--spec",
             "F(psi_ba_rf) & G(!psi_ba_ra)", "--policy", path("gaussian_const.pt")});
        QCOMPARE(wrong.code, 2);
        QVERIFY2(wrong.err.contains("gaussian_const.pt: policy is for environment 'toy'"),
                 qPrintable(wrong.err));
    }
};

QTEST_MAIN(TestPythonPolicy)
#include "tst_python_policy.moc"
