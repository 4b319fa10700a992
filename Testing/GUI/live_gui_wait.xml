<?xml version="1.0" ?>
<!-- Keeps the GUI's event loop running (live timer, renders) while test_live_gui.py takes screenshots. -->
<pqevents>
  <pqevent object="pqClientMainWindow" command="process_events" arguments="30000" />
</pqevents>
