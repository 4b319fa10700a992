// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUFigureDefaults
 * @brief   The skeleton's look in a 3D view from the first Show: segments as lit tubes.
 *
 * ParaView draws a polydata's lines one pixel wide; IMUSkeleton's stick figure then reads as
 * a scribble. When a representation of an IMUSkeleton figure (port 0) is made for a render
 * view, this auto-start component sets it to draw its lines as tubes (RenderLinesAsTubes,
 * LineWidth 8 px); every other representation, and any later change by the user, is left
 * alone. A plugin auto-start (paraview_plugin_add_auto_start), so it works for figures
 * made in the Pipeline Browser, from the Python shell or from a state file.
 */
#ifndef pqIMUFigureDefaults_h
#define pqIMUFigureDefaults_h

#include <QObject>

class pqRepresentation;

class pqIMUFigureDefaults : public QObject
{
  Q_OBJECT
  typedef QObject Superclass;

public:
  pqIMUFigureDefaults(QObject* parent = nullptr);
  ~pqIMUFigureDefaults() override = default;

  void onStartup();
  void onShutdown();

  /// Line width (px) of the figure's tubes.
  static constexpr double TubeWidth = 8.0;

private Q_SLOTS:
  void representationAdded(pqRepresentation* rep);

private:
  Q_DISABLE_COPY(pqIMUFigureDefaults)
};

#endif
