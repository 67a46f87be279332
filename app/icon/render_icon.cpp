// Renders the icon's SVG as the PNG sizes of the hicolor theme, at build time:
//   ltlens-render-icon ICON.svg OUT_DIR SIZE...   (writes OUT_DIR/SIZExSIZE/apps/ltlens.png)
#include <cstdio>
#include <cstdlib>

#include <QDir>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QSvgRenderer>

int main(int argc, char** argv)
{
    if (argc < 4) {
        std::fprintf(stderr, "usage: ltlens-render-icon ICON.svg OUT_DIR SIZE...\n");
        return 2;
    }
    qputenv("QT_QPA_PLATFORM", "offscreen"); // no display at build time
    QGuiApplication app(argc, argv);
    QSvgRenderer svg(QString::fromLocal8Bit(argv[1]));
    if (!svg.isValid()) {
        std::fprintf(stderr, "ltlens-render-icon: %s: not a valid SVG file\n", argv[1]);
        return 2;
    }
    for (int k = 3; k < argc; ++k) {
        const int size = std::atoi(argv[k]);
        if (size < 8 || size > 1024) {
            std::fprintf(stderr, "ltlens-render-icon: size %s: not 8 to 1024\n", argv[k]);
            return 2;
        }
        QImage image(size, size, QImage::Format_ARGB32_Premultiplied);
        image.fill(Qt::transparent);
        QPainter painter(&image);
        painter.setRenderHint(QPainter::Antialiasing);
        svg.render(&painter);
        painter.end();
        const QString dir = QString("%1/%2x%2/apps").arg(QString::fromLocal8Bit(argv[2])).arg(size);
        if (!QDir().mkpath(dir) || !image.save(dir + "/ltlens.png")) {
            std::fprintf(stderr, "ltlens-render-icon: cannot write %s/ltlens.png\n",
                         qPrintable(dir));
            return 2;
        }
    }
    return 0;
}
