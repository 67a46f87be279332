#pragma once

#include <ltlens/scene.h>

#include <QWidget>

namespace ltlens::widgets {

// Draws any environment's Scene by the shapes' roles; keeps the aspect ratio and follows the
// palette so it reads in light and dark themes.
class SceneView : public QWidget {
    Q_OBJECT
public:
    explicit SceneView(QWidget* parent = nullptr);
    void setScene(env::Scene scene);
    void clear();
    const env::Scene& scene() const { return m_scene; }
    QSize sizeHint() const override { return {320, 320}; }
    // Where the caption is drawn: the widget's bottom, as many lines as the wrapped caption needs
    // (parking's runs to three at the default width), but never more than half the widget.
    QRect captionRect() const;

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    env::Scene m_scene;
};

} // namespace ltlens::widgets
