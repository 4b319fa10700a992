# SPDX-License-Identifier: BSD-3-Clause
"""What the plugin's Qt widgets run in the ParaView GUI's Python (the "IMU Session" dock panel,
Plugin/Qt/pqIMUSessionPanel, and the camera toolbar, Plugin/Qt/pqIMUCameraToolbar): each
function acts on the active source or view, as a button does, and prints one line saying what
it did (the Output Messages, and the tests, read it). The work itself is in imumocap.session.
"""
from paraview import simple

from . import session

#: The sessions built in this GUI (imumocap.session.SESSIONS: by the panel, a script or a state).
_SESSIONS = session.SESSIONS


def _root(proxy):
    """The first proxy upstream of `proxy` that has no input (the recording or live source)."""
    while True:
        upstream = proxy.Input if "Input" in proxy.ListProperties() else None
        if isinstance(upstream, list):
            upstream = upstream[0] if upstream else None
        if upstream is None:
            return proxy
        proxy = upstream  # an output port is its proxy (with a Port) in paraview.simple


def _name(proxy):
    return simple.servermanager.ProxyManager().GetProxyName("sources", proxy) or proxy.GetXMLName()


def _active_session(build_missing=False):
    source = simple.GetActiveSource()
    if source is None:
        raise RuntimeError("select a recording or a live source in the Pipeline Browser first")
    root = _root(source)
    s = _SESSIONS.get(root.SMProxy)
    if s is None:
        # A pipeline this Python has not built (a reloaded .pvsm state, or made by hand).
        s = session.adopt(root)
    if s is None and build_missing:
        s = session.Session(root)
        s.info = session.describe(root)
        _SESSIONS[root.SMProxy] = s
    return s, root


def build_active(magnetometer=False, gyroscope=True, record_only=False):
    """The panel's "Build standard pipeline": the session for the active source (the
    recording or live source it comes from). For a live source, `magnetometer` and `gyroscope`
    are the thesis's "Mag Calib"/"Gyr Calib" check boxes and `record_only` its "Data Collect
    Only" (the station records; no model is built)."""
    _, root = _active_session()
    if record_only:
        s = session.record_only(root)  # registers itself in session.SESSIONS
        print("IMU Session: recording only from %s (%d sensors), no model; recording to %r"
              % (_name(root), len(s.info["sensors"]), s.settings.get("RecordingDirectory", "")))
        return s
    s = session.build(root)  # registers itself in session.SESSIONS
    if s.info["live"] and s.calibration is not None:
        session.set_calibration(s, magnetometer=magnetometer, gyroscope=gyroscope)
    print("IMU Session: built %s for %d sensors (%s); layout %r"
          % (" -> ".join(p.GetXMLName() for p in s.stages()), len(s.info["sensors"]),
             "live" if s.info["live"] else "recording", session.LAYOUT_NAME))
    return s


def sensor_view_active(sensor, stage):
    """The panel's Raw / Filtered / Calibration buttons for the selected sensor."""
    s, root = _active_session(build_missing=True)
    if stage != "raw" and s.calibration is None and s.filtering is None:
        raise RuntimeError("build the standard pipeline first (there is no %s stage yet)" % stage)
    session.sensor_views(s, sensor, stage)
    print("IMU Session: %s views of %s" % (stage, sensor))


def set_calibration_active(magnetometer, gyroscope):
    """The panel's live calibration check boxes, on the active source's session."""
    s, _ = _active_session()
    if s is None or s.calibration is None:
        return
    session.set_calibration(s, magnetometer=magnetometer, gyroscope=gyroscope)
    print("IMU Session: calibration of the magnetometers %s, of the gyroscopes %s"
          % ("on" if magnetometer else "off", "on" if gyroscope else "off"))


def camera_active(preset):
    """A camera toolbar button: the active 3D view seen from `preset` relative to the
    subject's facing."""
    view = simple.GetActiveView()
    if view is None or view.GetXMLName() != "RenderView":
        raise RuntimeError("make a 3D view showing an IMUSkeleton active first")
    session.camera(view, preset)
    print("IMU Session: camera %s" % preset)


def calibration_trials():
    """The sources a session's calibration can take its trial from: every pipeline source
    without an input (readers, stations), by name."""
    names = []
    for (name, _), proxy in sorted(simple.GetSources().items()):
        if "Input" not in proxy.ListProperties():
            names.append(name)
    return names


def set_calibration_trial_active(name, proxy_id=""):
    """The panel's "Calibration trial": the active session's IMUCalibration computes its
    calibration from the source `name` (a separate recording of the same sensors: turned
    through all directions, lying still), or from the session's own recording when `name` is
    empty. `proxy_id` (the proxy's global id, as the panel passes it) tells apart two sources
    of the same name, e.g. the same file opened twice."""
    s, root = _active_session()
    if s is None or s.calibration is None:
        raise RuntimeError("build the standard pipeline first (it has no calibration stage yet)")
    if not name and not proxy_id:
        s.calibration.Calibration = None
        print("IMU Session: the calibration uses the session's own recording")
        return
    trial = None
    for (source_name, source_id), proxy in simple.GetSources().items():
        if proxy_id and str(source_id) == str(proxy_id):
            trial = proxy
            name = source_name
    if trial is None and not proxy_id:
        trial = simple.FindSource(name)
    if trial is None:
        raise RuntimeError("no source %r (id %s) in the pipeline" % (name, proxy_id or "-"))
    if trial.SMProxy == root.SMProxy:
        s.calibration.Calibration = None
    else:
        s.calibration.Calibration = trial
    print("IMU Session: the calibration uses the trial %s" % name)


def sensor_axes_active(visible):
    """The panel's "Sensor axes" box: each sensor's axes on the figure of the active session."""
    s, _ = _active_session()
    if s is None or s.skeleton is None:
        raise RuntimeError("build the standard pipeline first (there is no figure yet)")
    session.sensor_axes(s, visible)
    print("IMU Session: sensor axes %s" % ("shown" if visible else "hidden"))
