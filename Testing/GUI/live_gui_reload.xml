<?xml version="1.0" ?>
<!-- After ParaView loaded the saved state (live.pvsm): the station came back stopped. Wait (test_live_gui.py checks
     the idle screen and the log), then do what the user does: select the station, tick Streaming,
     press Apply; keep the event loop running while the screenshots are taken. -->
<pqevents>
  <pqevent object="pqClientMainWindow" command="process_events" arguments="5000" />
  <pqevent object="pqClientMainWindow/pipelineBrowserDock/pipelineBrowser" command="currentChanged" arguments="/0/0|0" />
  <pqevent object="pqClientMainWindow/propertiesDock/propertiesPanel/scrollArea/qt_scrollarea_viewport/scrollAreaWidgetContents/PropertiesFrame/ProxyPanel/Streaming/CheckBox" command="set_boolean" arguments="true" />
  <pqevent object="pqClientMainWindow/propertiesDock/propertiesPanel/Accept" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow" command="process_events" arguments="22000" />
</pqevents>
