// TorchScript policy files: the tabular round trip, attribute validation and bad files.
// torch must come before Qt, whose `slots` macro breaks torch's headers.
// clang-format off
#include <torch/script.h>
// clang-format on

#include "env/ctf/ctf_model.h"
#include "experiment/experiment.h"
#include "env/ctf/ctf_product.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "env/ctf/ctf_policy.h"
#include "policy/policy_file.h"
#include "search/exact_evaluator.h"
#include "util/errors.h"

#include <cmath>
#include <fstream>
#include <optional>
#include <random>

#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QtTest>

#include <caffe2/serialize/inline_container.h>
#include <sys/stat.h>

using namespace ltlens;
using namespace ltlens::env::ctf;
using namespace ltlens::policy;

namespace {

const char* const kPaperBoard = LTLENS_SOURCE_DIR "/resources/maps/ctf_board_0002_obj.txt";
const char* const kPaperExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const char* const kBundledTarget = LTLENS_SOURCE_DIR "/resources/policies/ctf_paper_target.pt";
const char* const kTargetSpec = "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)";

const CtfModel& paperModel()
{
    static const CtfModel model(Map::load(kPaperBoard), Rules{});
    return model;
}

// Attributes of a hand-made policy module; nullopt leaves one out.
struct Attributes {
    std::optional<std::string> env = "ctf";
    std::optional<std::int64_t> obsDim = kObservationSize;
    std::optional<std::string> actionKind = "discrete";
    std::optional<std::int64_t> actionDim = kActionCount;
    std::optional<bool> squash = false;
    std::optional<std::string> obsDimAsString; // obs_dim with the wrong type
    bool envAsInt = false;                     // ltlens_env with the wrong type
    bool squashAsInt = false;                  // squash with the wrong type
};

const char* const kUniformForward = R"(
def forward(self, obs: Tensor) -> Tensor:
    return torch.zeros([obs.size(0), 5])
)";

// Writes a TorchScript module with the given attributes and forward method.
void writeModule(const std::string& file, const Attributes& a,
                 const char* forward = kUniformForward)
{
    torch::jit::Module m("HandMadePolicy");
    if (a.envAsInt)
        m.register_attribute("ltlens_env", c10::IntType::get(), std::int64_t(1));
    else if (a.env)
        m.register_attribute("ltlens_env", c10::StringType::get(), *a.env);
    if (a.obsDimAsString)
        m.register_attribute("obs_dim", c10::StringType::get(), *a.obsDimAsString);
    else if (a.obsDim)
        m.register_attribute("obs_dim", c10::IntType::get(), *a.obsDim);
    if (a.actionKind)
        m.register_attribute("action_kind", c10::StringType::get(), *a.actionKind);
    if (a.actionDim)
        m.register_attribute("action_dim", c10::IntType::get(), *a.actionDim);
    if (a.squashAsInt)
        m.register_attribute("squash", c10::IntType::get(), std::int64_t(0));
    else if (a.squash)
        m.register_attribute("squash", c10::BoolType::get(), *a.squash);
    m.define(forward);
    m.save(file);
}

QString errorOf(const std::function<void()>& f)
{
    try {
        f();
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

// A random log-policy over the paper board, with a few rows that put almost no mass on an action.
Eigen::MatrixXd randomLogPolicy(std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> logit(-6.0, 3.0);
    const int S = paperModel().stateCount();
    Eigen::MatrixXd lp(S, kActionCount);
    for (int s = 0; s < S; ++s) {
        for (int a = 0; a < kActionCount; ++a)
            lp(s, a) = logit(rng);
        if (s % 1000 == 0)
            lp(s, s % kActionCount) = -300.0;
        const double m = lp.row(s).maxCoeff();
        double sum = 0.0;
        for (int a = 0; a < kActionCount; ++a)
            sum += std::exp(lp(s, a) - m);
        for (int a = 0; a < kActionCount; ++a)
            lp(s, a) -= m + std::log(sum);
    }
    return lp;
}

} // namespace

class TestPolicyFile : public QObject {
    Q_OBJECT
private slots:
    // Both formats hold the same table: weights-only (the default) and TorchScript.
    void tablePolicyRoundTrip_data()
    {
        QTest::addColumn<bool>("weightsOnly");
        QTest::newRow("weights-only") << true;
        QTest::newRow("torchscript") << false;
    }

    void tablePolicyRoundTrip()
    {
        QFETCH(bool, weightsOnly);
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const std::string file = dir.filePath("table.pt").toStdString();
        const CtfModel& model = paperModel();
        const Eigen::MatrixXd saved = randomLogPolicy(31);
        saveCtfTablePolicy(file, model, saved, kTargetSpec,
                           weightsOnly ? TorchScriptPolicy::Format::WeightsOnly
                                       : TorchScriptPolicy::Format::TorchScript);

        const TorchScriptPolicy policy = TorchScriptPolicy::load(file);
        QCOMPARE(policy.isWeightsOnly(), weightsOnly);
        QVERIFY(policy.modelAttribute("cells").has_value());
        QCOMPARE(*policy.modelAttribute("cells"), model.cellCount());
        const PolicyInfo& info = policy.info();
        QCOMPARE(info.file, file);
        QCOMPARE(info.env, std::string("ctf"));
        QCOMPARE(info.obsDim, 5);
        QVERIFY(info.actionKind == ActionKind::Discrete);
        QCOMPARE(info.actionDim, 5);
        QVERIFY(!info.squash);
        QVERIFY(info.spec.has_value());
        QCOMPARE(*info.spec, std::string(kTargetSpec));
        policy.requireShape("ctf", kObservationSize, ActionKind::Discrete,
                            kActionCount); // no throw

        const Eigen::MatrixXd loaded = ctfLogPolicy(policy, model);
        QCOMPARE(loaded.rows(), Eigen::Index(model.stateCount()));
        QCOMPARE(loaded.cols(), Eigen::Index(kActionCount));
        int tiny = 0;
        for (int s = 0; s < model.stateCount(); ++s)
            for (int a = 0; a < kActionCount; ++a) {
                if (saved(s, a) < -80.0) {
                    // Stored as float logits clamped at -80.
                    QVERIFY(loaded(s, a) < -79.0 && loaded(s, a) > -81.0);
                    ++tiny;
                    continue;
                }
                if (std::abs(loaded(s, a) - saved(s, a)) >= 1e-5)
                    QFAIL(qPrintable(QString("state %1 action %2: %3 vs %4")
                                         .arg(s)
                                         .arg(a)
                                         .arg(loaded(s, a))
                                         .arg(saved(s, a))));
            }
        QVERIFY(tiny > 10);

        // The same file answers a batch of a few observations directly.
        ObservationBatch obs(2, kObservationSize);
        const int s1 = model.stateCount() - 1; // red dead
        encodeObservation(model, model.state(7),
                          std::span<float>(obs.row(0).data(), kObservationSize));
        encodeObservation(model, model.state(s1),
                          std::span<float>(obs.row(1).data(), kObservationSize));
        const Eigen::MatrixXd two = policy.logProbabilities(obs);
        QVERIFY((two.row(0) - saved.row(7)).cwiseAbs().maxCoeff() < 1e-5);
        QVERIFY((two.row(1) - saved.row(s1)).cwiseAbs().maxCoeff() < 1e-5);
        // Wrong observation width.
        const ObservationBatch narrow(3, 4);
        const QString err = errorOf([&] { policy.logProbabilities(narrow); });
        QVERIFY2(err.contains("4 columns") && err.contains("expects 5"), qPrintable(err));
    }

    // A table decodes observations by its own board; on another map it is refused, in both
    // formats.
    void tableForAnotherBoardIsRefused()
    {
        QTemporaryDir dir;
        const QString board = dir.filePath("small.txt");
        {
            std::ofstream out(board.toStdString());
            out << "1 1 0 0 0 6\n1 1 0 0 0 0\n1 1 0 0 0 0\n1 1 0 0 0 0\n1 1 0 0 0 0\n"
                   "7 1 0 0 0 0\n";
        }
        const CtfModel small(Map::load(board.toStdString()), Rules{});
        for (const auto format :
             {TorchScriptPolicy::Format::WeightsOnly, TorchScriptPolicy::Format::TorchScript}) {
            const std::string file = dir.filePath("t.ltp").toStdString();
            saveCtfTablePolicy(file, paperModel(), randomLogPolicy(5), kTargetSpec, format);
            const auto policy = TorchScriptPolicy::load(file);
            const QString err = errorOf([&] { ctfLogPolicy(policy, small); });
            QCOMPARE(err, QString::fromStdString(file) +
                              ": the table policy is for a 10 x 10 board with 96 free cells; the "
                              "experiment's map is 6 x 6 with 36");
        }
    }

    void notARegularFile()
    {
        QTemporaryDir dir;
        QCOMPARE(errorOf([&] { TorchScriptPolicy::load(dir.path().toStdString()); }),
                 dir.path() + ": not a regular file (a folder)");
        const QString fifo = dir.filePath("fifo");
        QVERIFY(::mkfifo(fifo.toUtf8().constData(), 0600) == 0);
        QCOMPARE(errorOf([&] { TorchScriptPolicy::load(fifo.toStdString()); }),
                 fifo + ": not a regular file (a FIFO)");
        QCOMPARE(errorOf([&] { TorchScriptPolicy::load("/dev/zero"); }),
                 QString("/dev/zero: not a regular file (a character device)"));
    }

    // TorchScript that does not compile: LibTorch's multi-line report becomes its first line.
    void compileErrorIsOneLine()
    {
        QTemporaryDir dir;
        const QString good = dir.filePath("good.pt"), bad = dir.filePath("bad.pt");
        writeModule(good.toStdString(), {});
        // The archive's code record, broken where LibTorch compiles it.
        {
            caffe2::serialize::PyTorchStreamReader reader(good.toStdString());
            caffe2::serialize::PyTorchStreamWriter writer(bad.toStdString());
            for (const auto& name : reader.getAllRecords()) {
                auto [data, size] = reader.getRecord(name);
                std::string bytes(static_cast<const char*>(data.get()), size);
                if (name.size() > 3 && name.compare(name.size() - 3, 3, ".py") == 0)
                    bytes.replace(bytes.find("return"), 6, "return )(");
                if (name.size() > 9 && name.compare(name.size() - 9, 9, "debug_pkl") == 0)
                    continue;
                if (name == "version")
                    continue; // the writer adds its own
                writer.writeRecord(name, bytes.data(), bytes.size());
            }
            writer.writeEndOfFile();
        }
        const QString err = errorOf([&] { TorchScriptPolicy::load(bad.toStdString()); });
        QVERIFY2(err.startsWith(bad + ": not a TorchScript policy file ("), qPrintable(err));
        QVERIFY2(!err.contains('\n'), qPrintable(err));
    }

    // The weights-only format's reader names the field of every problem.
    void weightsOnlyErrors_data()
    {
        QTest::addColumn<QByteArray>("header");
        QTest::addColumn<int>("dataBytes");
        QTest::addColumn<QString>("fragment");
        const QByteArray info =
            R"("ltlens_env":"ctf","obs_dim":2,"action_kind":"discrete","action_dim":3,)";
        const QByteArray tensors =
            R"("tensors":{"w0":{"dtype":"float32","shape":[2,3],"offset":0},"b0":{"dtype":"float32","shape":[3],"offset":24},"m":{"dtype":"float32","shape":[2],"offset":36},"s":{"dtype":"float32","shape":[2],"offset":44}})";
        const QByteArray mlp =
            R"("model":{"type":"mlp","activation":"tanh","layers":[["w0","b0"]],"obs_mean":"m","obs_std":"s"},)";
        QTest::newRow("not JSON") << QByteArray("{oops") << 0 << "the header is not valid JSON";
        QTest::newRow("no model") << "{" + info + R"("tensors":{}})" << 0
                                  << "the header needs the objects 'model' and 'tensors'";
        QTest::newRow("past the data")
            << "{" + info + mlp + tensors + "}" << 40
            << "tensors.m: its 8 bytes at offset 36 run past the end of the file's 40 bytes";
        QTest::newRow("unknown model")
            << "{" + info + R"("model":{"type":"cnn"},)" + tensors + "}" << 52
            << "model.type: unknown model 'cnn' (known: mlp, ctf-table, state-table)";
        QByteArray gelu = mlp;
        gelu.replace("tanh", "gelu");
        QTest::newRow("unknown activation") << "{" + info + gelu + tensors + "}" << 52
                                            << "model.activation: unknown activation 'gelu'";
        QByteArray wide = info;
        wide.replace("\"action_dim\":3", "\"action_dim\":4");
        QTest::newRow("last layer")
            << "{" + wide + mlp + tensors + "}" << 52
            << "model.layers: the last layer has 3 outputs, the policy needs 4";
        QByteArray badShape = tensors;
        badShape.replace("\"shape\":[3],\"offset\":24", "\"shape\":[2],\"offset\":24");
        QTest::newRow("bias shape") << "{" + info + mlp + badShape + "}" << 52
                                    << "model.layers[0] bias has shape [2], expected [3]";
        QTest::newRow("missing tensor")
            << "{" + info + mlp + R"("tensors":{}})" << 0 << "model.layers[0]: no tensor 'w0'";
        // dataBytes < 0: that many bytes of NaN.
        QTest::newRow("NaN weights") << "{" + info + mlp + tensors + "}" << -52
                                     << "tensors.w0: holds a value that is not finite";
    }

    void weightsOnlyErrors()
    {
        QFETCH(QByteArray, header);
        QFETCH(int, dataBytes);
        QFETCH(QString, fragment);
        QTemporaryDir dir;
        const QString file = dir.filePath("p.ltp");
        {
            std::ofstream out(file.toStdString(), std::ios::binary);
            out << "ltlens-policy 1\n" << header.size() << "\n" << header.toStdString();
            // Every tensor of ones (valid values, so the shapes decide), or of NaN.
            const float value = dataBytes < 0 ? std::nanf("") : 1.0F;
            for (int k = 0; k < std::abs(dataBytes) / 4; ++k)
                out.write(reinterpret_cast<const char*>(&value), sizeof value);
        }
        const QString err = errorOf([&] { TorchScriptPolicy::load(file.toStdString()); });
        QVERIFY2(err.startsWith(file + ": ") && err.contains(fragment), qPrintable(err));
        QVERIFY(!err.contains('\n'));
    }

    void headerThatDoesNotFit()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("p.ltp");
        {
            std::ofstream out(file.toStdString(), std::ios::binary);
            out << "ltlens-policy 1\n900\n{\"x\":1}";
        }
        QCOMPARE(errorOf([&] { TorchScriptPolicy::load(file.toStdString()); }),
                 file + ": line 2: a header of 900 bytes does not fit (7 bytes follow; at most "
                        "1048576)");
        // A module that is not an MLP ltlens trained has no weights-only form.
        const QString module = dir.filePath("m.pt");
        writeModule(module.toStdString(), {});
        const auto policy = TorchScriptPolicy::load(module.toStdString());
        const std::string out = dir.filePath("out.ltp").toStdString();
        QCOMPARE(errorOf([&] { policy.save(out); }),
                 QString::fromStdString(out) +
                     ": only MLP policies that ltlens trained can be written in the weights-only "
                     "format; write this one as TorchScript");
    }

    void requireShapeNamesWhatDiffers()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("uniform.pt");
        writeModule(file.toStdString(), {});
        const TorchScriptPolicy policy = TorchScriptPolicy::load(file.toStdString());
        auto check = [&](const std::function<void()>& f, const QStringList& fragments) {
            const QString err = errorOf(f);
            QVERIFY2(err.startsWith(file + ": "), qPrintable(err));
            for (const auto& fragment : fragments)
                QVERIFY2(err.contains(fragment), qPrintable(err + " lacks " + fragment));
        };
        check([&] { policy.requireShape("gridworld", 5, ActionKind::Discrete, 5); },
              {"'ctf'", "'gridworld'"});
        check([&] { policy.requireShape("ctf", 7, ActionKind::Discrete, 5); },
              {"obs_dim 5", "size 7"});
        check([&] { policy.requireShape("ctf", 5, ActionKind::Discrete, 4); },
              {"action_dim 5", "has 4"});
        check([&] { policy.requireShape("ctf", 5, ActionKind::Gaussian, 5); },
              {"discrete", "gaussian"});

        // A file written for another observation size is refused by the capture-the-flag reader.
        const QString wide = dir.filePath("wide.pt");
        Attributes a;
        a.obsDim = 7;
        writeModule(wide.toStdString(), a);
        const auto p7 = TorchScriptPolicy::load(wide.toStdString());
        QCOMPARE(p7.info().obsDim, 7);
        const QString err = errorOf([&] { ctfLogPolicy(p7, paperModel()); });
        QVERIFY2(err.startsWith(wide + ": ") && err.contains("obs_dim 7"), qPrintable(err));
        // ... and so is one with three actions.
        const QString three = dir.filePath("three.pt");
        Attributes b;
        b.actionDim = 3;
        writeModule(three.toStdString(), b);
        const QString err3 = errorOf(
            [&] { ctfLogPolicy(TorchScriptPolicy::load(three.toStdString()), paperModel()); });
        QVERIFY2(err3.startsWith(three + ": ") && err3.contains("action_dim 3"), qPrintable(err3));
    }

    void badAttributes()
    {
        QTemporaryDir dir;
        struct Case {
            const char* name;
            Attributes attributes;
            const char* fragment;
        };
        std::vector<Case> cases;
        Attributes noObs;
        noObs.obsDim.reset();
        cases.push_back({"no_obs.pt", noObs, "no attribute 'obs_dim'"});
        Attributes noSquash;
        noSquash.squash.reset();
        cases.push_back({"no_squash.pt", noSquash, "no attribute 'squash'"});
        Attributes stringObs;
        stringObs.obsDimAsString = "5";
        cases.push_back({"string_obs.pt", stringObs, "must be ints"});
        Attributes kind;
        kind.actionKind = "continuous";
        cases.push_back({"kind.pt", kind, "'continuous'"});
        Attributes zero;
        zero.actionDim = 0;
        cases.push_back({"zero.pt", zero, "action_dim is 0; expected 1 to 65536"});
        Attributes huge;
        huge.obsDim = std::int64_t(1) << 32 | 5; // must not be read as 5
        cases.push_back({"huge.pt", huge, "obs_dim is 4294967301"});
        Attributes intEnv;
        intEnv.envAsInt = true;
        cases.push_back({"int_env.pt", intEnv, "ltlens_env and action_kind must be strings"});
        Attributes intSquash;
        intSquash.squashAsInt = true;
        cases.push_back({"int_squash.pt", intSquash, "attribute squash must be a bool"});
        for (const auto& c : cases) {
            const QString file = dir.filePath(c.name);
            writeModule(file.toStdString(), c.attributes);
            const QString err = errorOf([&] { TorchScriptPolicy::load(file.toStdString()); });
            QVERIFY2(err.startsWith(file + ": "), qPrintable(c.name + (": " + err)));
            QVERIFY2(err.contains(c.fragment), qPrintable(err));
            QVERIFY(!err.contains('\n'));
        }
    }

    void noForwardMethod()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("no_forward.pt");
        writeModule(file.toStdString(), {}, R"(
def act(self, obs: Tensor) -> Tensor:
    return torch.zeros([obs.size(0), 5])
)");
        const QString err = errorOf([&] { TorchScriptPolicy::load(file.toStdString()); });
        QCOMPARE(err, file + ": policy module has no forward method");
    }

    // Every policy writer names the file it could not write, in one line.
    void unwritableFile()
    {
        QTemporaryDir dir;
        const QString good = dir.filePath("good.pt");
        writeModule(good.toStdString(), {});
        const auto policy = TorchScriptPolicy::load(good.toStdString());
        const std::string target = dir.filePath("missing/dir/x.pt").toStdString();
        const QString prefix = QString::fromStdString(target) + ": cannot write the policy file (";
        const auto ts = TorchScriptPolicy::Format::TorchScript;
        const QString e1 = errorOf([&] { policy.save(target, ts); });
        QVERIFY2(e1.startsWith(prefix) && !e1.contains('\n'), qPrintable(e1));
        const QString e2 = errorOf([&] { policy.save(target, kTargetSpec, ts); });
        QVERIFY2(e2.startsWith(prefix) && !e2.contains('\n'), qPrintable(e2));
        const QString e3 = errorOf(
            [&] { saveCtfTablePolicy(target, paperModel(), randomLogPolicy(3), kTargetSpec); });
        QVERIFY2(e3.startsWith(prefix) && !e3.contains('\n'), qPrintable(e3));
        QVERIFY(!QFile::exists(QString::fromStdString(target)));
        // A module written without a spec gets one.
        const QString withSpec = dir.filePath("with_spec.pt");
        policy.save(withSpec.toStdString(), kTargetSpec, ts);
        const auto back = TorchScriptPolicy::load(withSpec.toStdString());
        QVERIFY(back.info().spec && *back.info().spec == kTargetSpec);
    }

    // Gaussian forwards that return the wrong thing, and a discrete one that returns a tuple.
    void badGaussianOutputs()
    {
        QTemporaryDir dir;
        Attributes gaussian;
        gaussian.actionKind = "gaussian";
        gaussian.actionDim = 2;
        const ObservationBatch obs = ObservationBatch::Constant(4, kObservationSize, 0.5f);

        const QString tensorFile = dir.filePath("tensor.pt");
        writeModule(tensorFile.toStdString(), gaussian, R"(
def forward(self, obs: Tensor) -> Tensor:
    return torch.zeros([obs.size(0), 2])
)");
        const auto tensor = TorchScriptPolicy::load(tensorFile.toStdString());
        QCOMPARE(errorOf([&] { tensor.gaussian(obs); }),
                 tensorFile +
                     ": forward must return a tuple (mean, log_std) for a Gaussian policy");

        const QString nanFile = dir.filePath("gaussian_nan.pt");
        writeModule(nanFile.toStdString(), gaussian, R"(
def forward(self, obs: Tensor) -> Tuple[Tensor, Tensor]:
    z = torch.zeros([obs.size(0), 2])
    return z, z / z
)");
        const auto nan = TorchScriptPolicy::load(nanFile.toStdString());
        QCOMPARE(errorOf([&] { nan.gaussian(obs); }),
                 nanFile + ": the policy returned NaN for some of 4 observations");

        const QString goodFile = dir.filePath("gaussian_good.pt");
        writeModule(goodFile.toStdString(), gaussian, R"(
def forward(self, obs: Tensor) -> Tuple[Tensor, Tensor]:
    return obs[:, 0:2] * 2.0, torch.full([obs.size(0), 2], -1.0)
)");
        const auto good = TorchScriptPolicy::load(goodFile.toStdString());
        const GaussianBatch g = good.gaussian(obs);
        QCOMPARE(g.mean.rows(), Eigen::Index(4));
        QCOMPARE(g.mean(3, 1), 1.0);
        QCOMPARE(g.logStd(0, 0), -1.0);
        // A Gaussian policy has no log-probabilities, a discrete one no mean.
        QVERIFY(errorOf([&] { good.logProbabilities(obs); }).contains("need a discrete policy"));

        const QString tupleFile = dir.filePath("tuple.pt");
        writeModule(tupleFile.toStdString(), {}, R"(
def forward(self, obs: Tensor) -> Tuple[Tensor, Tensor]:
    z = torch.zeros([obs.size(0), 5])
    return z, z
)");
        const auto tuple = TorchScriptPolicy::load(tupleFile.toStdString());
        QCOMPARE(errorOf([&] { tuple.logProbabilities(obs); }),
                 tupleFile + ": forward must return a tensor of logits for a discrete policy");
        QVERIFY(errorOf([&] { tuple.gaussian(obs); }).contains("need a Gaussian policy"));
    }

    // Damaged archives found by tests/fuzz: each is refused with one line naming the file, and
    // the pickle check stops LibTorch from filling 4 GB first.
    void damagedArchives_data()
    {
        QTest::addColumn<QString>("file");
        QTest::addColumn<QString>("fragment");
        QTest::newRow("pickle length past the end") << "huge_length.pt"
                                                    << "runs past the end";
        QTest::newRow("unpickler out_of_range") << "damaged_pickle.pt"
                                                << "not a TorchScript policy file";
    }

    void damagedArchives()
    {
        QFETCH(QString, file);
        QFETCH(QString, fragment);
        const QString path = QString(LTLENS_SOURCE_DIR "/tests/data/policy/") + file;
        QElapsedTimer t;
        t.start();
        const QString err = errorOf([&] { TorchScriptPolicy::load(path.toStdString()); });
        QVERIFY2(err.startsWith(path + ": ") && err.contains(fragment), qPrintable(err));
        QVERIFY(!err.contains('\n'));
        QVERIFY2(t.elapsed() < 5000, "the damaged file was read for seconds");
    }

    void badOutputs()
    {
        QTemporaryDir dir;
        const QString nanFile = dir.filePath("nan.pt");
        writeModule(nanFile.toStdString(), {}, R"(
def forward(self, obs: Tensor) -> Tensor:
    z = torch.zeros([obs.size(0), 5])
    return z / z
)");
        const auto nan = TorchScriptPolicy::load(nanFile.toStdString());
        ObservationBatch obs = ObservationBatch::Constant(6, kObservationSize, 0.5f);
        const QString nanErr = errorOf([&] { nan.logProbabilities(obs); });
        QVERIFY2(nanErr.startsWith(nanFile + ": ") && nanErr.contains("NaN") &&
                     nanErr.contains("6 of 6"),
                 qPrintable(nanErr));

        const QString shapeFile = dir.filePath("shape.pt");
        writeModule(shapeFile.toStdString(), {}, R"(
def forward(self, obs: Tensor) -> Tensor:
    return torch.zeros([obs.size(0), 3])
)");
        const auto shape = TorchScriptPolicy::load(shapeFile.toStdString());
        const QString shapeErr = errorOf([&] { shape.logProbabilities(obs); });
        QVERIFY2(shapeErr.startsWith(shapeFile + ": ") && shapeErr.contains("[6, 3]") &&
                     shapeErr.contains("[6, 5]"),
                 qPrintable(shapeErr));

        const QString throwsFile = dir.filePath("throws.pt");
        writeModule(throwsFile.toStdString(), {}, R"(
def forward(self, obs: Tensor) -> Tensor:
    return obs[:, 0:5].mm(torch.zeros([7, 5]))
)");
        const auto throwing = TorchScriptPolicy::load(throwsFile.toStdString());
        const QString throwErr = errorOf([&] { throwing.logProbabilities(obs); });
        QVERIFY2(throwErr.startsWith(throwsFile + ": ") && throwErr.contains("forward failed"),
                 qPrintable(throwErr));
        QVERIFY(!throwErr.contains('\n'));
    }

    void notAPolicyFile()
    {
        QTemporaryDir dir;
        const QString garbage = dir.filePath("garbage.pt");
        {
            std::ofstream out(garbage.toStdString(), std::ios::binary);
            const char bytes[] = "PK\x03\x04 this is not a TorchScript archive \x00\x01\x02\xff";
            out.write(bytes, sizeof bytes);
        }
        const QString err = errorOf([&] { TorchScriptPolicy::load(garbage.toStdString()); });
        QVERIFY2(err.startsWith(garbage + ": ") && err.contains("not a TorchScript policy file"),
                 qPrintable(err));
        QVERIFY(!err.contains('\n'));

        const QString missing = dir.filePath("missing.pt");
        const QString err2 = errorOf([&] { TorchScriptPolicy::load(missing.toStdString()); });
        QVERIFY2(err2.startsWith(missing + ": ") && err2.contains("cannot open"), qPrintable(err2));

        // A map file is not a policy either.
        const QString err3 = errorOf([&] { TorchScriptPolicy::load(kPaperBoard); });
        QVERIFY2(err3.startsWith(QString(kPaperBoard) + ": "), qPrintable(err3));
    }

    void bundledTargetLoads()
    {
        const TorchScriptPolicy policy = TorchScriptPolicy::load(kBundledTarget);
        QCOMPARE(policy.info().env, std::string("ctf"));
        QCOMPARE(policy.info().obsDim, 5);
        QCOMPARE(policy.info().actionDim, 5);
        QVERIFY(policy.info().actionKind == ActionKind::Discrete);
        QVERIFY(policy.info().spec.has_value());
        const Experiment ex = loadExperiment(kPaperExperiment);
        const logic::Explanation spec = logic::parseExplanation(*policy.info().spec, ex.predicates);
        const logic::Explanation expected = logic::parseExplanation(kTargetSpec, ex.predicates);
        QVERIFY(logic::canonicalKey(spec) == logic::canonicalKey(expected));

        const Eigen::MatrixXd lp = ctfLogPolicy(policy, paperModel());
        QCOMPARE(lp.rows(), Eigen::Index(paperModel().stateCount()));
        for (Eigen::Index s = 0; s < lp.rows(); ++s) {
            double sum = 0.0;
            for (Eigen::Index a = 0; a < lp.cols(); ++a)
                sum += std::exp(lp(s, a));
            QVERIFY(std::abs(sum - 1.0) < 1e-5);
        }

        // It is the soft-optimal policy of its spec at temperature 0.01 (up to float storage).
        const learn::CtfProduct product(paperModel(), ex.predicates);
        LearnerConfig learner = ex.learner;
        learner.temperature = 0.01;
        const Eigen::MatrixXd trained =
            search::trainTabularPolicy(product, expected, learner, ex.reward);
        double diff = 0.0;
        for (Eigen::Index s = 0; s < lp.rows(); ++s)
            for (Eigen::Index a = 0; a < lp.cols(); ++a)
                diff = std::max(diff, std::abs(std::exp(trained(s, a)) - std::exp(lp(s, a))));
        QVERIFY2(diff < 1e-4, qPrintable(QString("max probability difference %1").arg(diff)));
    }
};

QTEST_APPLESS_MAIN(TestPolicyFile)
#include "tst_policy_file.moc"
