<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="IMUVirtualSubject" class="vtkIMUVirtualSubject" label="IMU Virtual Subject"
                 base_proxygroup="imu_shared" base_proxyname="IMUBodyMeasures">
      <Documentation
        short_help="Simulated person wearing 16 IMUs performing the thesis's tasks."
        long_help="Simulates the thesis's 16 (optionally 17) body-worn IMUs with physically consistent signals, ground truth and optical markers.">
        The virtual subject stands at the origin of an East-North-Up frame and performs quiet standing or the
        thesis's tasks A, B or C (Hahn and Marr 2017, ch. VI), the sensor calibration of ch. V before the
        sensors are put on (task 4: the sensors on a table 1 m in front of the subject, still, rotated by hand
        through all directions, still; the subject stands still in the anatomical pose), or walks (task 5).
        Placement, PlacementTilt and SoftTissue put the sensors elsewhere on their segments and let them move
        on the soft tissue; MagFloorDisturbance disturbs the magnetic field near the floor. Outputs: 0 IMU (time, point_ACCEL m/s^2,
        point_GYRO rad/s, point_MAGN uT; the true sensor errors in field data), 1 Orientation (true point_ORNT,
        w x y z sensor-to-earth), 2 JointAngles (joint_JNTANG, degrees, ISB conventions), 3 Markers (the 30
        optical markers, m, at MarkerRate), 4 JointCentres (the stick figure, m). Segment frames follow the ISB
        (X anterior, Y superior, Z right); the sensor mounting follows the thesis (x along the segment, z away
        from the body).
      </Documentation>
      <IntVectorProperty name="Task" command="SetTask" number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="QuietStanding"/>
          <Entry value="1" text="ShoulderAbduction"/>
          <Entry value="2" text="ElbowFlexion"/>
          <Entry value="3" text="HipFlexion"/>
          <Entry value="4" text="SensorCalibration"/>
          <Entry value="5" text="Walking"/>
        </EnumerationDomain>
        <Documentation>The movement performed. Tasks 0-3 start and end in the anatomical pose with a clap (2 s still, clap, 1 s still, repetitions, 1 s still, clap, 2 s still). Quiet standing: postural sway; A: bilateral shoulder abduction/adduction to 90 deg in the frontal plane; B: bilateral elbow flexion/extension to 90 deg; C: hip flexion/extension to 90 deg with the knee flexing to about 90 deg, alternating legs, right first (Hahn and Marr 2017, ch. VI). Sensor calibration (ch. V, before the sensors are put on): the 16 (17) sensors lie flat on random faces in a grid 8 cm apart on a table 1 m in front of the subject at 0.75 m; still for CalibrationStillBefore (gyroscope zero offset), then each is lifted 15 cm and rotated smoothly by hand for CalibrationRotation (a spin of up to 2.5 rad/s about the axis that was up while that axis tips over through a full turn in the vertical plane of the earth's field +-15 deg, with random irregularities; |rate| at most 3 rad/s), so that every axis reads all directions of gravity and the field (magnetometer min/max or ellipsoid calibration), then put back as it was and still for CalibrationStillAfter. The sensor errors are the same per RandomSeed as in the other tasks, so a calibration from task 4 applies to tasks 0-3; the subject stands still in the anatomical pose (joint angles 0, markers and joint centres constant); Repetitions, Speed, AmplitudeVariation, TimingVariation and NaturalMotion do not apply. Walking (task 5): 2 s still in the anatomical pose (the N-pose of a sensor-to-segment calibration), then Repetitions strides (one stride about 1.1 s / Speed, the pelvis moving forward in the facing direction at about 1.2 m/s x Speed) with normative sagittal hip, knee and ankle angles (smooth Fourier fits to Winter's and Perry's curves: hip -10 to 30 deg, knee 5 to 59 deg with the 16 deg loading-response flexion, ankle -13 to 10 deg), small hip ab/adduction and rotation, pelvic rotation, obliquity and tilt, trunk counter-rotation, arm swing (shoulder flexion -13 to 19 deg, elbow 15 to 30 deg); left and right half a stride apart; blended in over the first stride and out over the last; then 2 s still. The pelvis height follows the legs so that the lower foot is near the floor (within a few cm: no exact floor contact is modelled). No claps; AmplitudeVariation, TimingVariation and NaturalMotion do not apply.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CalibrationStillBefore" command="SetCalibrationStillBefore" number_of_elements="1" default_values="10" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="600"/>
        <Documentation>Task 4 (sensor calibration): seconds the sensors lie still on the table before the rotation (the thesis averages the still sensors for the gyroscope zero offset).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CalibrationRotation" command="SetCalibrationRotation" number_of_elements="1" default_values="40" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="10" max="600"/>
        <Documentation>Task 4 (sensor calibration): seconds of rotation through all directions (the thesis: 30 to 60 s); the rate ramps up and down smoothly over the first and last 2 s. Shorter rotations cover the sphere less well.</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CalibrationStillAfter" command="SetCalibrationStillAfter" number_of_elements="1" default_values="5" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="600"/>
        <Documentation>Task 4 (sensor calibration): seconds still on the table after the rotation.</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="Repetitions" command="SetRepetitions" number_of_elements="1" default_values="10">
        <IntRangeDomain name="range" min="0" max="1000"/>
        <Documentation>Number of repetitions (task C: in total, alternating legs, so 10 = 5 per leg; quiet standing: the standing lasts Repetitions x 4 s / Speed).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Speed" command="SetSpeed" number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="0.1" max="10"/>
        <Documentation>Speed factor: one repetition takes about 4 s / Speed.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="RandomSeed" command="SetRandomSeed" number_of_elements="1" default_values="1">
        <IntRangeDomain name="range" min="0" max="2147483647"/>
        <Documentation>Seed of every random choice (repetition timing and amplitude, sway, sensor errors, noise, marker gaps). The same seed gives identical output.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SamplingRate" command="SetSamplingRate" number_of_elements="1" default_values="60" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="1" max="10000"/>
        <Documentation>IMU sampling rate in Hz (the thesis's system: 60 Hz). Also the rate of the orientation, joint-angle and joint-centre outputs.</Documentation>
        <Hints><Unit text="Hz"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="HeadingDeg" command="SetHeadingDeg" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="-360" max="360"/>
        <Documentation>Direction the subject faces in degrees clockwise from North (earth frame East-North-Up; 0 = facing +y).</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="IncludeHead" command="SetIncludeHead" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Adds the optional 17th sensor on the head (and the neck joint angle).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="AmplitudeVariation" command="SetAmplitudeVariation" number_of_elements="1" default_values="0.03">
        <DoubleRangeDomain name="range" min="0" max="0.5"/>
        <Documentation>Relative standard deviation of the repetition amplitudes (clamped to +-15 %).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TimingVariation" command="SetTimingVariation" number_of_elements="1" default_values="0.05">
        <DoubleRangeDomain name="range" min="0" max="0.5"/>
        <Documentation>Relative standard deviation of the repetition durations (clamped to +-30 %).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NaturalMotion" command="SetNaturalMotion" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Slight motion of the joints not involved in the task (A: elbows flex a little; B: shoulders flex a little; C: trunk extends, lifted foot plantar-flexes).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="IdealSensors" command="SetIdealSensors" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Noiseless signals: no bias, drift, noise, hard/soft iron, saturation or quantisation (mounting misalignment and the magnetic disturbance are kept: they are not sensor errors).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MountingMisalignment" command="SetMountingMisalignment" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="45"/>
        <Documentation>Standard deviation in degrees of a random rotation of each sensor on its segment.</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="Placement" command="SetPlacement" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Thesis"/>
          <Entry value="1" text="Front"/>
          <Entry value="2" text="Lateral"/>
          <Entry value="3" text="Posterior"/>
          <Entry value="4" text="Random"/>
        </EnumerationDomain>
        <Documentation>Where the sensors sit on their segments. Thesis: the thesis's mounting (x along the segment, z away from the body; limb sensors on the lateral side). Front, Lateral, Posterior: the upper arm, forearm, thigh and shank sensors on the anterior (z = segment +X), lateral or posterior (z = segment -X) surface at the nominal height and distance from the bone, each turned on the surface by a random quarter turn (x down, across or up); the trunk, scapula, hand, foot and head sensors keep their nominal surface with a random quarter turn. Random: every limb sensor anywhere around its limb (a uniform angle about the long axis) and every sensor turned on its surface by a uniform angle. The draws come from a RandomSeed stream of their own (the other outputs are unchanged); the actual mounting relative to the thesis's is &lt;point&gt;_MOUNTING_MISALIGNMENT.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="PlacementTilt" command="SetPlacementTilt" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="30"/>
        <Documentation>Largest tilt in degrees of a sensor off its surface (the skin's curvature, straps): uniform in [0, PlacementTilt] about a random axis in the surface plane, per sensor and RandomSeed; applies to every Placement.</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SoftTissue" command="SetSoftTissue" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="20"/>
        <Documentation>Amplitude in degrees of the soft-tissue wobble: at each heel strike (walking) or at each repetition's start and end (tasks 1-3) the thigh and shank sensors (upper arm and forearm at 0.3 of it) turn on their segment about its long axis in a damped oscillation (thigh 16 Hz, shank 19 Hz, upper arm 14 Hz, forearm 17 Hz; rising over about 30 ms, decaying with 50 ms) and rock 0.3 times as much about the surface tangent. The segments and so the joint angles, joint centres and markers do not change; the gyroscope, accelerometer and orientation of the sensors include it. 0 = off.</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="TPose" command="SetTPose" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Walking only: the subject starts in a T-pose (upper arms abducted 90 degrees in the frontal plane, palms down, elbows straight) for 2 s, lowers the arms over 1 s and stands 1 s in the anatomical pose before the strides, which so start 2 s later. For IMUSkeleton's ReferencePose T-pose.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="GyroNoiseDensity" command="SetGyroNoiseDensity" number_of_elements="1" default_values="0.000175" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Gyroscope white noise density in rad/s/sqrt(Hz) (per-sample std = density x sqrt(SamplingRate)); default 0.01 deg/s/sqrt(Hz).</Documentation>
        <Hints><Unit text="rad/s/sqrtHz"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GyroBiasStd" command="SetGyroBiasStd" number_of_elements="1" default_values="0.0087" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Standard deviation in rad/s of the constant gyroscope bias drawn per sensor and axis (default 0.5 deg/s). The truth is in the IMU table's field data (&lt;point&gt;_GYRO_BIAS).</Documentation>
        <Hints><Unit text="rad/s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GyroBiasRandomWalk" command="SetGyroBiasRandomWalk" number_of_elements="1" default_values="3e-05" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="0.1"/>
        <Documentation>Gyroscope bias random walk in rad/s/sqrt(s).</Documentation>
        <Hints><Unit text="rad/s/sqrts"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GyroFullScale" command="SetGyroFullScale" number_of_elements="1" default_values="34.906585039886593" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000"/>
        <Documentation>Gyroscope full scale in rad/s (default 2000 deg/s); readings clip at +-this. 0 disables.</Documentation>
        <Hints><Unit text="rad/s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GyroLSB" command="SetGyroLSB" number_of_elements="1" default_values="0.0010652644360316952" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Gyroscope quantisation step in rad/s (default 2000 deg/s / 32768). 0 disables.</Documentation>
        <Hints><Unit text="rad/s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AccelNoiseDensity" command="SetAccelNoiseDensity" number_of_elements="1" default_values="0.002" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Accelerometer white noise density in m/s^2/sqrt(Hz) (about 200 ug/sqrt(Hz)).</Documentation>
        <Hints><Unit text="m/s^2/sqrtHz"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AccelBiasStd" command="SetAccelBiasStd" number_of_elements="1" default_values="0.05" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="5"/>
        <Documentation>Standard deviation in m/s^2 of the constant accelerometer bias per sensor and axis (truth: &lt;point&gt;_ACCEL_BIAS).</Documentation>
        <Hints><Unit text="m/s^2"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AccelFullScale" command="SetAccelFullScale" number_of_elements="1" default_values="156.9064" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="10000"/>
        <Documentation>Accelerometer full scale in m/s^2 (default 16 g). 0 disables.</Documentation>
        <Hints><Unit text="m/s^2"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AccelLSB" command="SetAccelLSB" number_of_elements="1" default_values="0.0047884033203125" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Accelerometer quantisation step in m/s^2 (default 16 g / 32768). 0 disables.</Documentation>
        <Hints><Unit text="m/s^2"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagHardIronStd" command="SetMagHardIronStd" number_of_elements="1" default_values="10" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000"/>
        <Documentation>Standard deviation in uT of the hard-iron offset per sensor and axis (truth: &lt;point&gt;_MAGN_HARDIRON).</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagSoftIronStd" command="SetMagSoftIronStd" number_of_elements="1" default_values="0.02">
        <DoubleRangeDomain name="range" min="0" max="0.3"/>
        <Documentation>Standard deviation of the entries of the symmetric soft-iron error E (the reading is (I + E) m + h; truth: &lt;point&gt;_MAGN_SOFTIRON, 9 values row-major).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagNoiseStd" command="SetMagNoiseStd" number_of_elements="1" default_values="0.3" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>Magnetometer white noise, std per sample in uT.</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagFullScale" command="SetMagFullScale" number_of_elements="1" default_values="4900" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100000"/>
        <Documentation>Magnetometer full scale in uT. 0 disables.</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagLSB" command="SetMagLSB" number_of_elements="1" default_values="0.15" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>Magnetometer quantisation step in uT. 0 disables.</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagneticFieldHorizontal" command="SetMagneticFieldHorizontal" number_of_elements="1" default_values="22" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000"/>
        <Documentation>Horizontal intensity of the earth's field in uT.</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagneticInclination" command="SetMagneticInclination" number_of_elements="1" default_values="62.35" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="-89" max="89"/>
        <Documentation>Inclination (dip) of the earth's field in degrees below the horizon (22 uT at 62.35 deg gives (0, 22, -42) uT).</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagneticDeclination" command="SetMagneticDeclination" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="-180" max="180"/>
        <Documentation>Declination in degrees east of North.</Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagDisturbance" command="SetMagDisturbance" number_of_elements="3" default_values="0 0 0" panel_widget="imu_unit">
        <Documentation>Local magnetic disturbance in uT (earth frame) added to the field seen by sensors near MagDisturbanceCenter during the disturbance window.</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagDisturbanceCenter" command="SetMagDisturbanceCenter" number_of_elements="3" default_values="0 0 1" panel_widget="imu_unit">
        <Documentation>Centre of the disturbed region in m (earth frame).</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagDisturbanceRadius" command="SetMagDisturbanceRadius" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>Radius of the disturbed region in m; 0 = every sensor.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagDisturbanceStart" command="SetMagDisturbanceStart" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100000"/>
        <Documentation>Start of the disturbance window in s.</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagDisturbanceEnd" command="SetMagDisturbanceEnd" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100000"/>
        <Documentation>End of the disturbance window in s; End &lt;= Start means the whole trial.</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagFloorDisturbance" command="SetMagFloorDisturbance" number_of_elements="3" default_values="0 0 0" panel_widget="imu_unit">
        <Documentation>Magnetic disturbance near the floor (steel in the floor, force plates) in uT, earth frame, its value at z = 0; a sensor at height z sees MagFloorDisturbance / (1 + (z / MagFloorDisturbanceHeight)^3). Added to the earth's field and the local disturbance; 0 0 0 = off.</Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagFloorDisturbanceHeight" command="SetMagFloorDisturbanceHeight" number_of_elements="1" default_values="0.2" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="10"/>
        <Documentation>Height scale of the floor disturbance in m: at this height it has fallen to half. With 0.2 m the foot sensors see about 96 %, the shanks about 25 %, the thighs about 2 %, the pelvis about 1 % and the sternum about 0.3 %.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MarkerRate" command="SetMarkerRate" number_of_elements="1" default_values="100" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="1" max="10000"/>
        <Documentation>Optical marker sampling rate in Hz (the thesis's Qualisys Oqus: 100 Hz).</Documentation>
        <Hints><Unit text="Hz"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MarkerNoiseStd" command="SetMarkerNoiseStd" number_of_elements="1" default_values="0.0002" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="0.1"/>
        <Documentation>Marker position noise, std per coordinate in m.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MarkerGapRate" command="SetMarkerGapRate" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>Gaps (occlusions, NaN runs) started per marker and second.</Documentation>
        <Hints><Unit text="1/s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MarkerGapMeanLength" command="SetMarkerGapMeanLength" number_of_elements="1" default_values="0.2" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.001" max="100"/>
        <Documentation>Mean length of a gap in s (exponentially distributed, at least one sample).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <PropertyGroup label="Task">
        <Property name="Task"/>
        <Property name="TPose"/>
        <Property name="Repetitions"/>
        <Property name="Speed"/>
        <Property name="RandomSeed"/>
        <Property name="SamplingRate"/>
        <Property name="HeadingDeg"/>
        <Property name="IncludeHead"/>
        <Property name="AmplitudeVariation"/>
        <Property name="TimingVariation"/>
        <Property name="NaturalMotion"/>
        <Property name="CalibrationStillBefore"/>
        <Property name="CalibrationRotation"/>
        <Property name="CalibrationStillAfter"/>
      </PropertyGroup>
      <PropertyGroup label="Body">
        <Property name="BodyHeight"/>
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
      <PropertyGroup label="Sensor errors">
        <Property name="IdealSensors"/>
        <Property name="MountingMisalignment"/>
        <Property name="Placement"/>
        <Property name="PlacementTilt"/>
        <Property name="SoftTissue"/>
        <Property name="GyroNoiseDensity"/>
        <Property name="GyroBiasStd"/>
        <Property name="GyroBiasRandomWalk"/>
        <Property name="GyroFullScale"/>
        <Property name="GyroLSB"/>
        <Property name="AccelNoiseDensity"/>
        <Property name="AccelBiasStd"/>
        <Property name="AccelFullScale"/>
        <Property name="AccelLSB"/>
        <Property name="MagHardIronStd"/>
        <Property name="MagSoftIronStd"/>
        <Property name="MagNoiseStd"/>
        <Property name="MagFullScale"/>
        <Property name="MagLSB"/>
        <Property name="MagneticFieldHorizontal"/>
        <Property name="MagneticInclination"/>
        <Property name="MagneticDeclination"/>
        <Property name="MagDisturbance"/>
        <Property name="MagDisturbanceCenter"/>
        <Property name="MagDisturbanceRadius"/>
        <Property name="MagDisturbanceStart"/>
        <Property name="MagDisturbanceEnd"/>
        <Property name="MagFloorDisturbance"/>
        <Property name="MagFloorDisturbanceHeight"/>
      </PropertyGroup>
      <PropertyGroup label="Markers">
        <Property name="MarkerRate"/>
        <Property name="MarkerNoiseStd"/>
        <Property name="MarkerGapRate"/>
        <Property name="MarkerGapMeanLength"/>
      </PropertyGroup>
      <OutputPort name="IMU" index="0"/>
      <OutputPort name="Orientation" index="1"/>
      <OutputPort name="JointAngles" index="2"/>
      <OutputPort name="Markers" index="3"/>
      <OutputPort name="JointCentres" index="4"/>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
        <!-- Apply opens one chart of the true joint angles, not a spreadsheet per port. -->
        <View type="None" port="0"/>
        <View type="None" port="1"/>
        <View type="XYChartView" port="2"/>
        <View type="None" port="3"/>
        <View type="None" port="4"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
