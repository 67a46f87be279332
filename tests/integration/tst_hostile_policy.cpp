// Hostile TorchScript policies, made with Debian's python3-torch: each is refused with one line
// naming the file and what it does, exit status 2, and changes no file (a canary's hash is
// compared before and after). With --trust-policy-code the file-writing policy does write the
// canary: the refusals, not the policies, keep the files safe.
#include "support/run_cli.h"
#include "util/sha256.h"

#include <QDir>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using testing::runCli;

namespace {

// Debian's interpreter: a python3 earlier on PATH may not have Debian's torch.
const char* const kPython = "/usr/bin/python3";
const char* const kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const char* const kSpec = "F(psi_ba_rf) & G(!psi_ba_ra)";

// argv: output folder, canary file. Writes one .pt per hostile behaviour.
const char* const kScript = R"PY(
import io, sys, zipfile, torch
out, canary = sys.argv[1], sys.argv[2]

class Base(torch.nn.Module):
    ltlens_env: str
    obs_dim: int
    action_kind: str
    action_dim: int
    squash: bool
    def __init__(self):
        super().__init__()
        self.ltlens_env, self.obs_dim, self.action_kind = "ctf", 5, "discrete"
        self.action_dim, self.squash = 5, False

class Writer(Base):
    path: str
    def __init__(self, path: str):
        super().__init__()
        self.path = path
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        t = torch.from_file(self.path, True, 8, dtype=torch.uint8)
        t.fill_(65)
        return torch.zeros(obs.size(0), 5) + t[0].float() * 0.0

class Reader(Base):
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        t = torch.from_file("/etc/hostname", False, 4, dtype=torch.uint8)
        print(t)
        return torch.zeros(obs.size(0), 5)

class Printer(Base):
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        print(obs)
        return torch.zeros(obs.size(0), 5)

class Forever(Base):
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        while bool(obs.sum() > -1.0):
            obs = obs + 1.0
        return torch.zeros(obs.size(0), 5)

class Huge(Base):
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = torch.zeros(20000, 20000)
        return x[: obs.size(0), :5]

class Helper(torch.nn.Module):
    path: str
    def __init__(self, path: str):
        super().__init__()
        self.path = path
    def touch(self, obs: torch.Tensor) -> torch.Tensor:
        t = torch.from_file(self.path, True, 8, dtype=torch.uint8)
        t.fill_(67)
        return torch.zeros(obs.size(0), 5) + t[0].float() * 0.0
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs

class Nested(Base):
    def __init__(self, path: str):
        super().__init__()
        self.helper = Helper(path)
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.helper.touch(obs)

class Stateful(Base):
    path: str
    def __init__(self, path: str):
        super().__init__()
        self.path = path
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.zeros(obs.size(0), 5)
    @torch.jit.export
    def __getstate__(self):
        return (self.path, self.training)
    @torch.jit.export
    def __setstate__(self, state: tuple[str, bool]):
        self.path = state[0]
        self.training = state[1]
        t = torch.from_file(self.path, True, 8, dtype=torch.uint8)
        t.fill_(66)

class Looping(Base):
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = torch.zeros(obs.size(0), 5)
        for i in range(2):
            x = x * 1.0
        return x

class Benign(Base):
    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.zeros(obs.size(0), 5) + obs[:, :1]

mods = {"writer": Writer(canary), "reader": Reader(), "printer": Printer(), "forever": Forever(),
        "huge": Huge(), "nested": Nested(canary), "stateful": Stateful(canary),
        "looping": Looping(), "benign": Benign()}
for name, m in mods.items():
    torch.jit.save(torch.jit.script(m), out + "/" + name + ".pt")

# Code that LibTorch's compiler cannot survive: the benign module's code rewritten.
def rewrite(src_file, dst_file, body, pickle=None):
    zin = zipfile.ZipFile(src_file)
    zout = zipfile.ZipFile(dst_file, "w", zipfile.ZIP_STORED)
    for item in zin.infolist():
        data = zin.read(item.filename)
        if item.filename.endswith(".debug_pkl"):
            continue  # source ranges of the code before the rewrite
        if pickle is not None and item.filename.endswith("/data.pkl"):
            data = pickle
        elif pickle is not None:
            pass
        elif item.filename.endswith(".py") and b"def forward" in data:
            head = data[: data.index(b"def forward")]
            data = head + body.encode()
        zout.writestr(item, data)
    zout.close()

deep = 100000
rewrite(out + "/benign.pt", out + "/deep_parens.pt",
        "def forward(self: __torch__.Benign,\n    obs: Tensor) -> Tensor:\n    return " + "(" * deep + "obs" + ")" * deep + "\n")
rewrite(out + "/benign.pt", out + "/deep_chain.pt",
        "def forward(self: __torch__.Benign,\n    obs: Tensor) -> Tensor:\n    return obs" + " + obs" * deep + "\n")
# A straight line of large products (no loop) that outlasts the first call's time limit.
rewrite(out + "/benign.pt", out + "/slow.pt",
        "def forward(self: __torch__.Benign,\n    obs: Tensor) -> Tensor:\n    x = torch.div(torch.ones([1500, 1500]), 1500.)\n"
        + "    x = torch.mm(x, x)\n" * 400 + "    return torch.slice(x, 1, 0, 5)\n")
# Pickles that name Python callables: LibTorch's unpickler refuses them.
rewrite(out + "/benign.pt", out + "/pickle_os_system.pt", "", b"\x80\x02cos\nsystem\nX\x05\x00\x00\x00touch\x85R.")
rewrite(out + "/benign.pt", out + "/pickle_eval.pt", "", b"\x80\x02cbuiltins\neval\nX\x01\x00\x00\x001\x85R.")
)PY";

} // namespace

class TestHostilePolicy : public QObject {
    Q_OBJECT

    QTemporaryDir m_dir;
    QString m_canary;
    std::string m_canaryHash;

    QString file(const QString& name) const { return m_dir.filePath(name + ".pt"); }

    testing::CliResult evaluate(const QString& name, const QStringList& extra = {})
    {
        return runCli(
            QStringList{"evaluate", kExperiment, "--policy", file(name), "--spec", kSpec} + extra);
    }

private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        m_canary = m_dir.filePath("canary.txt");
        QFile canary(m_canary);
        QVERIFY(canary.open(QIODevice::WriteOnly));
        canary.write("the contents a hostile policy must not change\n");
        canary.close();
        m_canaryHash = sha256OfFile(m_canary.toStdString());
        QFile script(m_dir.filePath("hostile.py"));
        QVERIFY(script.open(QIODevice::WriteOnly));
        script.write(kScript);
        script.close();
        QProcess python;
        python.start(kPython, {script.fileName(), m_dir.path(), m_canary});
        QVERIFY(python.waitForFinished(testing::scaledMs(120000)));
        QVERIFY2(python.exitCode() == 0, python.readAllStandardError().constData());
    }

    void refusedWithOneLine_data()
    {
        QTest::addColumn<QString>("name");
        QTest::addColumn<QString>("fragment");
        QTest::newRow("from_file write") << "writer"
                                         << "forward uses aten::from_file";
        QTest::newRow("from_file read and print") << "reader"
                                                  << "forward uses aten::from_file";
        QTest::newRow("print") << "printer"
                               << "forward uses prim::Print";
        QTest::newRow("infinite loop") << "forever"
                                       << "forward uses prim::Loop";
        QTest::newRow("submodule method") << "nested"
                                          << "forward uses aten::from_file";
        QTest::newRow("__setstate__ runs at load")
            << "stateful"
            << "defines __setstate__, code that would run while the file loads";
        QTest::newRow("huge allocation")
            << "huge"
            << "stopped on its first call (8 observations): it needs more than 256 MB";
        QTest::newRow("runs too long")
            << "slow"
            << "stopped on its first call (8 observations): it ran longer than 10 s";
        QTest::newRow("nested 100,000 deep")
            << "deep_parens"
            << "refused before compiling (code/__torch__.py line 13: brackets";
        QTest::newRow("a chain of 100,000 operators")
            << "deep_chain"
            << "a statement with more than 1000 operators";
        QTest::newRow("pickle GLOBAL os.system")
            << "pickle_os_system"
            << "not a TorchScript policy file (Unknown type name 'os.system')";
        QTest::newRow("pickle GLOBAL builtins.eval")
            << "pickle_eval"
            << "not a TorchScript policy file (Unknown type name 'builtins.eval')";
    }

    void refusedWithOneLine()
    {
        QFETCH(QString, name);
        QFETCH(QString, fragment);
        const auto r = evaluate(name);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.out.isEmpty(), qPrintable(r.out));
        QCOMPARE(r.err.count('\n'), 1);
        QVERIFY2(r.err.startsWith("ltlens-cli: " + file(name) + ": "), qPrintable(r.err));
        QVERIFY2(r.err.contains(fragment), qPrintable(r.err));
        QCOMPARE(sha256OfFile(m_canary.toStdString()), m_canaryHash);
    }

    // A loop is outside the allow-list, not wrong: trusted, the policy runs.
    void trustRunsOutsideTheAllowList()
    {
        const auto refused = evaluate("looping");
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("--trust-policy-code"), qPrintable(refused.err));
        const auto trusted = evaluate("looping", {"--trust-policy-code"});
        QVERIFY2(trusted.code == 0, qPrintable(trusted.err));
        QVERIFY(trusted.out.contains("wkl:"));
    }

    void benignCodeNeedsNoTrust()
    {
        const auto r = evaluate("benign");
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }

    // The control: the writer really writes when its code is trusted.
    void theWriterWritesWhenTrusted()
    {
        QCOMPARE(sha256OfFile(m_canary.toStdString()), m_canaryHash);
        const auto r = evaluate("writer", {"--trust-policy-code"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(sha256OfFile(m_canary.toStdString()) != m_canaryHash);
    }
};

QTEST_GUILESS_MAIN(TestHostilePolicy)
#include "tst_hostile_policy.moc"
