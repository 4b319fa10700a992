<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <IMUBaseStationProxy name="IMUBaseStation" class="vtkIMUBaseStation" label="IMU Base Station">
      <Documentation
        short_help="Live source: a base station's IMUs streaming into the pipeline (simulated, USB XBus, Delsys Trigno, replay)."
        long_help="Streams a base station's sensors live into the pipeline as the project's data contract over a rolling window, optionally recording the session as a Motion-BIDS dataset.">
        A live source. Turn Streaming on and the sensors' samples flow in; the GUI polls the source 20 times a second
        and the downstream filters (Butterworth, orientation fusion, skeleton) update with it. Drivers: Simulated (the
        virtual subject performing a task, streamed in real time through the same XBus decoder as USB data, so anybody
        can try the live mode without hardware), USB XBus (Xsens MTi over native USB: every matching device is one
        tracked point, configured to send packet counter, sample time, acceleration, rate of turn and magnetic field at
        Rate), Delsys Trigno (the Trigno Control Utility's TCP server, the thesis's hardware) and Replay (a Motion-BIDS
        recording at real or scaled speed). Output: a table with time (s; session sample index / rate) and, per tracked
        point, point_ACCEL (m/s^2), point_GYRO (rad/s), point_MAGN (uT, or a.u. from an MTi) and point_ORNT (w x y z)
        when the device sends an orientation, over the last WindowLength seconds; NaN where a sample is missing (a lost
        packet is marked, never invented). Field data: LiveStream, LiveSessionId, LiveFirstSample (session index of row
        0), LiveSessionSamples, counters of received, dropped and erroneous packets, and LiveEvents. Device losses,
        rejoins, timeouts and packet errors appear as warnings; a driver error stops streaming. With a
        RecordingDirectory the session is written while it streams (sub-Subject/[ses-Session/]motion/..._motion.tsv,
        flushed 4 times a second, so a crash loses at most the last quarter second and leaves a readable dataset).
        Settings other than Streaming take effect the next time streaming starts.
      </Documentation>
      <IntVectorProperty name="Driver" command="SetDriver" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Simulated"/>
          <Entry value="1" text="USBXBus"/>
          <Entry value="2" text="DelsysTrigno"/>
          <Entry value="3" text="Replay"/>
        </EnumerationDomain>
        <Documentation>The base station. Simulated: the virtual subject (no hardware needed). USB XBus: Xsens MTi devices on native USB through libusb (each device one tracked point). Delsys Trigno: the Trigno Control Utility's TCP server at TrignoHost. Replay: the Motion-BIDS recording ReplayFileName.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Streaming" command="SetStreaming" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Streaming on (the session starts at the next update) or off (the session stops, the recording is finalised and the last window stays in the output).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="WindowLength" command="SetWindowLength" number_of_elements="1" default_values="10" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.1" max="3600"/>
        <Documentation>Seconds of the rolling window in the output (the whole session is in the recording).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Rate" command="SetRate" number_of_elements="1" default_values="60" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="1" max="2000"/>
        <Documentation>Sampling rate in Hz the sensors are configured to (Simulated and USB XBus; the Trigno server and a replayed recording have their own). The thesis's system: 60 Hz.</Documentation>
        <Hints><Unit text="Hz"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaxLag" command="SetMaxLag" number_of_elements="1" default_values="0.25" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="60"/>
        <Documentation>Seconds a row waits for a late device: once the newest device is this far ahead, the laggard's cells of that row are left missing (and its late samples counted).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <StringVectorProperty name="Mapping" command="SetMapping" number_of_elements="1" default_values="">
        <Documentation>Device-to-point mapping, entries deviceId=point separated by ';' or ',' (e.g. 037004F2=pelvis;037004F3=sternum). Devices not listed keep the driver's name for them (the virtual subject's sensor names, a recording's points), else take the thesis's 16 tracked points in order (pelvis, sternum, shoulder_left, ...), else their id.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="SimulatedTask" command="SetSimulatedTask" number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="QuietStanding"/>
          <Entry value="1" text="ShoulderAbduction"/>
          <Entry value="2" text="ElbowFlexion"/>
          <Entry value="3" text="HipFlexion"/>
          <Entry value="4" text="SensorCalibration"/>
        </EnumerationDomain>
        <Documentation>Simulated driver: the virtual subject's task (as in IMU Virtual Subject; sampled at Rate, default sensor errors, seed 1).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SimulatedRepetitions" command="SetSimulatedRepetitions" number_of_elements="1" default_values="10">
        <IntRangeDomain name="range" min="1" max="1000"/>
        <Documentation>Simulated driver: repetitions of the task in one trial.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SimulatedSpeed" command="SetSimulatedSpeed" number_of_elements="1" default_values="1" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="1000"/>
        <Documentation>Simulated driver: real-time factor of the stream (1 = real time, 2 = twice as fast).</Documentation>
        <Hints><Unit text="x real time"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="SimulatedLoop" command="SetSimulatedLoop" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Simulated driver: start the trial again at its end (packet counters run on) instead of stopping.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="ReplayFileName" command="SetReplayFileName" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>Replay driver: the recording's _motion.tsv (Motion-BIDS; its channels.tsv and motion.json are found beside it). Each tracked point with ACCEL, GYRO, MAGN or ORNT channels is one device.</Documentation>
        <Hints>
          <FileChooser extensions="tsv" file_description="Motion-BIDS recording"/>
        </Hints>
      </StringVectorProperty>
      <DoubleVectorProperty name="ReplaySpeed" command="SetReplaySpeed" number_of_elements="1" default_values="1" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="1000"/>
        <Documentation>Replay driver: real-time factor (1 = as recorded).</Documentation>
        <Hints><Unit text="x real time"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="ReplayLoop" command="SetReplayLoop" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Replay driver: start the recording again at its end instead of stopping.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="TrignoHost" command="SetTrignoHost" number_of_elements="1" default_values="127.0.0.1">
        <Documentation>Delsys Trigno: host name or address of the computer running the Trigno Control Utility.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="TrignoCommandPort" command="SetTrignoCommandPort" number_of_elements="1" default_values="50040">
        <IntRangeDomain name="range" min="1" max="65535"/>
        <Documentation>Delsys Trigno: TCP command port of the Trigno Control Utility (SDK default 50040).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="TrignoIMU" command="SetTrignoIMU" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Delsys Trigno: read the IM auxiliary port of Trigno IM and Avanti sensors (acceleration, rate of turn and magnetic field per sensor, 9 values each; SDK port 50044), so the session has GYRO and MAGN and reaches orientation fusion and the skeleton. Off: the legacy accelerometer-only port (50042; GYRO and MAGN stay empty).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="TrignoDataPort" command="SetTrignoDataPort" number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0" max="65535"/>
        <Documentation>Delsys Trigno: TCP port of the auxiliary data stream; 0 (default): the SDK's port, 50044 with TrignoIMU, else 50042.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="UsbOrientation" command="SetUsbOrientation" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>USB XBus: also configure the devices to send their own orientation estimate (point_ORNT; MTi-10 series devices have none).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="RecordingDirectory" command="SetRecordingDirectory" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>Root folder of the Motion-BIDS dataset the session is recorded into while it streams (created if needed; dataset_description.json, participants.tsv, scans.tsv and the motion files). Empty: no recording.</Documentation>
        <Hints>
          <UseDirectoryName/>
        </Hints>
      </StringVectorProperty>
      <StringVectorProperty name="Subject" command="SetSubject" number_of_elements="1" default_values="01">
        <Documentation>Recording: BIDS subject label (letters and digits).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="Session" command="SetSession" number_of_elements="1" default_values="">
        <Documentation>Recording: BIDS session label (letters and digits); empty for none.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="Task" command="SetTask" number_of_elements="1" default_values="live">
        <Documentation>Recording: BIDS task label (letters and digits).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="Run" command="SetRun" number_of_elements="1" default_values="">
        <Documentation>Recording: BIDS run index (digits); empty takes the first run number not yet recorded, so each streaming session gets its own file. An existing run is never overwritten.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="TrackingSystem" command="SetTrackingSystem" number_of_elements="1" default_values="imu">
        <Documentation>Recording: the tracksys label of the file names (letters and digits).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="RawCapture" command="SetRawCapture" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Recording: also keep every byte the devices sent, beside the motion files, so the session can be decoded again later (needs a RecordingDirectory).</Documentation>
      </IntVectorProperty>
      <PropertyGroup label="Station">
        <Property name="Driver"/>
        <Property name="Streaming"/>
        <Property name="WindowLength"/>
        <Property name="Rate"/>
        <Property name="MaxLag"/>
        <Property name="Mapping"/>
      </PropertyGroup>
      <PropertyGroup label="Simulated">
        <Property name="SimulatedTask"/>
        <Property name="SimulatedRepetitions"/>
        <Property name="SimulatedSpeed"/>
        <Property name="SimulatedLoop"/>
      </PropertyGroup>
      <PropertyGroup label="Replay">
        <Property name="ReplayFileName"/>
        <Property name="ReplaySpeed"/>
        <Property name="ReplayLoop"/>
      </PropertyGroup>
      <PropertyGroup label="Hardware">
        <Property name="TrignoHost"/>
        <Property name="TrignoCommandPort"/>
        <Property name="TrignoIMU"/>
        <Property name="TrignoDataPort"/>
        <Property name="UsbOrientation"/>
      </PropertyGroup>
      <PropertyGroup label="Recording">
        <Property name="RecordingDirectory"/>
        <Property name="Subject"/>
        <Property name="Session"/>
        <Property name="Task"/>
        <Property name="Run"/>
        <Property name="TrackingSystem"/>
        <Property name="RawCapture"/>
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
        <LiveSource interval="50"/>
        <!-- The plugin's GUI part redraws every view downstream (Plugin/Qt/pqIMULiveFollower.h). -->
        <LiveSourceRendersConsumers/>
      </Hints>
    </IMUBaseStationProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
