<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUSkeleton" class="vtkIMUSkeleton" label="IMU Skeleton"
                 base_proxygroup="imu_shared" base_proxyname="IMUBodyMeasures">
      <Documentation
        short_help="Stick figure and joint angles from tracked-point orientations."
        long_help="Assembles the thesis's 16-segment body model (optional head) from the pelvis using each segment's sensor orientation; outputs the skeleton at the current time and the joint angles over the whole trial.">
        Input: a table with point_ORNT quaternions (w x y z, sensor-to-earth), e.g. from IMU Orientation Fusion
        or a file. Each segment takes the orientation of one tracked point (default from the names; Mapping and
        MappingFile put any point on any segment), corrected by the sensor mounting (Thesis: sensor x along the
        segment, z away from the body; or an N-pose calibration over ReferenceWindow, in which the subject stands
        in the anatomical pose). The chain is assembled from the pelvis as in Hahn and Marr 2017, ch. IV: hips
        along the pelvis axis, thigh, shank, foot; trunk, shoulder, upper arm, forearm, hand; optional head.
        Output 0 "Skeleton": points at every joint and end point (name, segment_id, orientation, axis_x/y/z) and
        one line per segment (segment_id, segment_name, orientation, axis_x/y/z, length) at the current time.
        Output 1 "JointAngles": time, joint_JNTANG (3 components, ISB: Wu et al. 2002, 2005, degrees) and
        joint_included_JNTANG (the thesis's eq. 3 angle between adjacent segment vectors, degrees) for shoulders,
        elbows, wrists, hips, knees, ankles and the trunk (and neck with the head). Output 2 "JointCentres":
        time, landmark_POS (the figure's points over the trial, m; for IMU Optical Overlay) and segment_ORNT
        (each segment's orientation, segment to earth; for the BVH Writer); empty on a live stream). A segment without a sensor
        stops its chain with a warning naming it. On a live stream (a window of a session: field data
        LiveStream = 1, LiveSessionId, LiveFirstSample, LiveSessionSamples) the skeleton is incremental: it is
        calibrated once per session (N-pose mountings as soon as the window holds the ReferenceWindow, in session
        time; the thesis's mounting with the first window) and the calibration kept; segment orientations and
        joint angles are computed only for the samples new since the last update, the earlier rows of the
        JointAngles window come from the previous output (LiveProcessedSamples counts the rows computed), and the
        Skeleton output shows the newest sample. A ReferenceWindow that left the live window before the
        calibration is an error.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>A table of the data contract with a time column (s) and point_ORNT arrays (4 components w x y z); point_ACCEL is used by the per-sensor-heading calibration.</Documentation>
      </InputProperty>
      <OutputPort name="Skeleton" index="0" id="port0"/>
      <OutputPort name="JointAngles" index="1" id="port1"/>
      <OutputPort name="JointCentres" index="2" id="port2"/>
      <DoubleVectorProperty name="AnkleHeight" command="SetAnkleHeight" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="2"/>
        <Documentation>Segment length in m, ankle joint above the floor (default 0.039 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <StringVectorProperty name="SubjectFile" command="SetSubjectFile" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>Optional JSON subject file with numeric members height, ankle_height, pelvis_width, trunk, shoulder, upper_arm, forearm, hand, thigh, shank, foot, head (m, > 0); its values replace the properties above. Errors name file, line and column.</Documentation>
        <Hints><FileChooser extensions="json" file_description="Subject measurements"/></Hints>
      </StringVectorProperty>
      <StringVectorProperty name="Mapping" command="SetMapping" number_of_elements="1" default_values="" panel_widget="imu_sensor_mapping">
        <Documentation>Sensor-to-segment mapping entries "segment=point" separated by commas, e.g. "pelvis=lower_back,thigh_left=imu7"; "segment=" removes a segment's sensor. Segments: pelvis, thorax, scapula_left/right, upper_arm_, forearm_, hand_, thigh_, shank_, foot_ left/right, head (or their tracked-point names such as sternum, upper_leg_left). Applied over MappingFile and the default (each segment takes the point of its own name, aliases such as hip or l_thigh accepted; a scapula without a sensor rides on the sternum sensor).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="MappingFile" command="SetMappingFile" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>Optional text file of "segment=point" lines ('#' comments), applied before Mapping.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Mounting" command="SetMounting" number_of_elements="1" default_values="3">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Thesis"/>
          <Entry value="1" text="NPose"/>
          <Entry value="2" text="NPosePerSensorHeading"/>
          <Entry value="3" text="NPoseFunctional"/>
        </EnumerationDomain>
        <Documentation>Sensor-to-segment rotation. NPoseFunctional (default, any placement): each segment's long axis from gravity in the still pose (ReferenceWindow, detected by default), its flexion axis from the gyroscopes over the rest of the trial (from the rate of the sensor's orientations where the input has no point_GYRO, e.g. an Xsens export of matrices) (hinge fits at knees, elbows, hips and ankles, Seel, Raisch and Schauer 2014, constrained to the segments' transverse plane; hands, feet or head moving rigidly with a calibrated neighbour take its axis); the body's facing from those axes, so sensors sharing one earth frame (magnetometers) take their whole mounting from the pose, and sensors without one keep the fitted axes with their earth frames aligned in the pose. What could not be determined is a warning naming the joint or sensor; the CalibrationNotes field data of JointAngles say what was found and how well. A sensor moving in the reference window is an error naming it. Without a still pose it falls back to the thesis mounting with a warning. Thesis: the nominal mounting (sensor x along the segment, z away from the body; the pelvis sensor's x along the hips); warns, naming the sensors, when gravity in a still pose contradicts it. NPose: the subject stands in the anatomical pose (arms hanging, palms forward) during ReferenceWindow; each sensor's rotation on its segment is measured there (sensors sharing one earth frame), the facing from the nominal mounting. Per-sensor heading: inclination on the segment from gravity (ACCEL), heading from the nominal mounting, and each sensor's frame aligned to the body's.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ReferenceWindow" command="SetReferenceWindow" number_of_elements="2" default_values="0 0" panel_widget="imu_unit">
        <Documentation>Start and end in s of the still reference (N-pose) window used by the calibrations. An end not after the start (default 0 0) detects it: the first stretch of at least 1 s in which every mapped sensor's gyroscope stays below 0.3 rad/s (0.1 s trimmed at both ends, at most 3 s used); live, the calibration then waits until the session has run 8 s (the default 10 s live window still holds its start).</Documentation>
        <Hints><Unit text="s" used="ReferenceWindowUsed" port="1"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="ReferencePose" command="SetReferencePose" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="N-pose"/>
          <Entry value="1" text="T-pose"/>
        </EnumerationDomain>
        <Documentation>The still pose the subject holds in ReferenceWindow: N-pose (standing, arms at the sides, palms facing the thighs) or T-pose (arms abducted 90 degrees in the frontal plane, palms down, elbows straight), which then reads as 90 degrees of shoulder abduction. Used by the N-pose calibrations and NPoseFunctional; with a T-pose the elbows are not fitted (their axis is vertical in the pose), so without a shared earth frame the arm sensors' turn stays pose-only with a warning naming them.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ReferenceTolerance" command="SetReferenceTolerance" number_of_elements="1" default_values="3" panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>A sensor rotating by more than this many degrees within ReferenceWindow gives a warning with the angle (the subject was not still); with NPoseFunctional it is an error naming the sensor, the angle and its rate.</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="EstimateHeading" command="SetEstimateHeading" number_of_elements="1" default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>N-pose calibration: estimate the subject's facing in the reference pose from the sensors (NPose: mean heading fitting the nominal mounting; NPoseFunctional: from the fitted flexion axes); off: use ReferenceHeading.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ReferenceHeading" command="SetReferenceHeading" number_of_elements="1" default_values="0" panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="-360" max="360"/>
        <Documentation>Facing in the reference pose in degrees clockwise from North (earth East-North-Up), when not estimated; the per-sensor-heading calibration always uses it.</Documentation>
        <Hints><Unit text="deg" used="ReferenceHeading" port="1"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="Root" command="SetRoot" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="PelvisFixed"/>
          <Entry value="1" text="LowestPointOnGround"/>
        </EnumerationDomain>
        <Documentation>Pelvis fixed: the mid-hip stays above the origin at the standing hip height (thesis ch. IV). Lowest point on ground: the figure is moved vertically so its lowest joint or end point is on the floor z = 0 (thesis, for gait).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ShoulderSequence" command="SetShoulderSequence" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="YXY"/>
          <Entry value="1" text="XZY"/>
        </EnumerationDomain>
        <Documentation>Shoulder (humerus relative to thorax) angles: ISB Euler Y-X-Y (plane_of_elevation, elevation, axial_rotation; Wu et al. 2005) or Cardan X-Z-Y (abduction, flexion, axial_rotation), which avoids the Y-X-Y singularity with the arm hanging.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="IncludeHead" command="SetIncludeHead" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Adds the head segment (the optional 17th sensor) and the neck angle.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="FunctionalKneeAxis" command="SetFunctionalKneeAxis" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Functional knee-axis calibration: per leg the knee hinge axis is fitted by least squares from the thigh and shank gyroscopes (point_GYRO; Seel, Raisch and Schauer, Sensors 14(4), 2014) over KneeAxisWindow, and the shank sensor's mounting is turned about the shank's long axis so that this axis is the segment's flexion axis (ISB Z, to the subject's right); the thigh's mounting is trusted. For sensors worn turned around the shank, which the N-pose with per-sensor heading cannot see. The axis sign comes from the shared earth frame, or without one from the correlation of the thigh's and shank's horizontal accelerations (point_ACCEL), else from the knee not hyperextending. Too little knee motion in the window keeps the mounting with a warning; the JointAngles field data KneeAxisLeft/KneeAxisRight say what was done.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="KneeAxisWindow" command="SetKneeAxisWindow" number_of_elements="2" default_values="0 0" panel_widget="imu_unit">
        <Documentation>Start and end in s of the knee-axis fit and of NPoseFunctional's functional movements (a part of the trial where the joints flex, e.g. walking); an end not after the start (default 0 0) uses every sample outside ReferenceWindow.</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="KneeAxisMinimumRange" command="SetKneeAxisMinimumRange" number_of_elements="1" default_values="20" panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>Knee flexion range in degrees (5th to 95th percentile over KneeAxisWindow) below which the knee-axis calibration keeps the shank's mounting, with a warning (too little knee motion to fit the axis).</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="KneeAxisLowPass" command="SetKneeAxisLowPass" number_of_elements="1" default_values="3" panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000"/>
        <Documentation>Cutoff in Hz of the zero-phase Butterworth low-pass applied to the gyroscopes before the knee-axis fit (0: none). Sensors on soft tissue wobble about the segment's long axis at heel strike (the qmt recording's thighs: up to 26 rad/s), which on raw rates pulls the fit onto the long axis; the segments' gait motion lies mostly below 3 Hz.</Documentation>
        <Hints><Unit text="Hz"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="MaximumTimeSteps" command="SetMaximumTimeSteps" number_of_elements="1" default_values="3000" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1000000"/>
        <Documentation>At most this many time steps are advertised (the time column decimated evenly); any time in the range can still be shown. 0 advertises only the time range (small state files for long trials).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TimestepValues" information_only="1" repeatable="1">
        <TimeStepsInformationHelper/>
        <Documentation>The advertised time steps (s).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TimeRange" information_only="1">
        <TimeRangeInformationHelper/>
        <Documentation>First and last entry of the input's time column (s).</Documentation>
      </DoubleVectorProperty>
      <!-- Plugin/Qt/pqIMUBodyMeasuresWidget: one table of the measures, "from height" for a 0, the
           values in use after Apply. -->
      <PropertyGroup label="Body" panel_widget="imu_body_measures">
        <Property name="SubjectFile"/>
        <Property name="BodyHeight"/>
        <Property name="AnkleHeight"/>
        <Property name="PelvisWidth"/>
        <Property name="TrunkLength"/>
        <Property name="ShoulderLength"/>
        <Property name="UpperArmLength"/>
        <Property name="ForearmLength"/>
        <Property name="HandLength"/>
        <Property name="ThighLength"/>
        <Property name="ShankLength"/>
        <Property name="FootLength"/>
        <Property name="HeadLength"/>
      </PropertyGroup>
      <PropertyGroup label="Sensors">
        <Property name="Mapping"/>
        <Property name="MappingFile"/>
        <Property name="Mounting"/>
        <Property name="ReferenceWindow"/>
        <Property name="ReferencePose"/>
        <Property name="ReferenceTolerance"/>
        <Property name="EstimateHeading"/>
        <Property name="ReferenceHeading"/>
        <Property name="FunctionalKneeAxis"/>
        <Property name="KneeAxisWindow"/>
        <Property name="KneeAxisMinimumRange"/>
        <Property name="KneeAxisLowPass"/>
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
        <!-- Apply opens the figure only; the angles and joint centres are shown where the user
             asks (the IMU Session panel builds the joint-angle chart). -->
        <View type="None" port="1"/>
        <View type="None" port="2"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
