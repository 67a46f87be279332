#include "ltlens/version.h"
#include "main_window.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QTimer>

#include <cstdio>

int main(int argc, char** argv)
{
    QApplication app(argc, argv);
    QApplication::setApplicationName("ltlens");
    QApplication::setOrganizationName("ltlens");
    QApplication::setApplicationVersion(ltlens::kVersion);

    QCommandLineParser parser;
    parser.setApplicationDescription("ltlens: explain a reinforcement-learning policy as F(phi_F) & G(phi_G)");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument("experiment", "experiment file (.json) to open");
    QCommandLineOption screenshot("screenshot", "render the window offscreen to FILE (PNG) and quit", "FILE");
    parser.addOption(screenshot);
    parser.process(app);

    ltlens::gui::MainWindow window;
    const QStringList args = parser.positionalArguments();
    const bool shot = parser.isSet(screenshot);
    if (!args.isEmpty() && !window.openExperiment(args.front(), !shot) && shot) {
        std::fprintf(stderr, "ltlens: %s\n", qPrintable(window.lastError()));
        return 2;
    }
    if (shot) {
        window.show();
        QApplication::processEvents();
        if (!window.grab().save(parser.value(screenshot))) {
            std::fprintf(stderr, "ltlens: cannot write %s\n", qPrintable(parser.value(screenshot)));
            return 2;
        }
        return 0;
    }
    window.show();
    return QApplication::exec();
}
