<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUCalibration"
                 class="vtkIMUCalibration"
                 label="IMU Calibration">
      <Documentation
        long_help="Calibrates magnetometer (hard/soft iron), gyroscope (zero offset) and accelerometer (offset/scale) and corrects a trial."
        short_help="Sensor calibration applied to a trial.">
        Corrects the ACCEL, GYRO and MAGN arrays of a trial (the table contract: a 'time'
        column in seconds, &lt;point&gt;_&lt;TYPE&gt; arrays) with a per-sensor calibration:
        m_corr = S (m - b), w_corr = w - b_g, a_corr = K (a - b_a). The calibration is loaded
        from CalibrationFile when given; else it is computed from the optional Calibration
        input (a recording in which the sensors are turned through all directions and held
        still, thesis ch. V); else from the trial itself. Magnetometer: per-axis min/max
        centring (the thesis) or a least-squares ellipsoid fit (hard and soft iron), with
        its residual and the coverage of the sphere. Gyroscope: mean over the first
        automatically detected still period, or over a time window that must be still.
        Accelerometer: offset and per-axis scale from several still orientations. The
        parameters go into the output's field data (&lt;point&gt;_MAGN_OFFSET, _MAGN_MATRIX,
        _MAGN_FIT_RESIDUAL, _MAGN_COVERAGE, _GYRO_OFFSET, _ACCEL_OFFSET, ...) and can be
        saved to a JSON file keyed by tracked point, so one calibration serves consecutive
        sessions in the same place.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>
          The trial to correct: a table with a 'time' column (seconds) and &lt;point&gt;_ACCEL
          (m/s^2), &lt;point&gt;_GYRO (rad/s) and &lt;point&gt;_MAGN (uT) arrays.
        </Documentation>
      </InputProperty>
      <InputProperty name="Calibration" command="SetInputConnection" port_index="1" null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Hints>
          <Optional/>
        </Hints>
        <Documentation>
          Optional calibration trial of the same sensors (same tracked-point names) from
          which the calibration is computed: the sensors turned through all directions for
          the magnetometer, a still period for the gyroscope, several still orientations
          for the accelerometer. Without it (and without CalibrationFile) the trial itself
          is used.
        </Documentation>
      </InputProperty>
      <IntVectorProperty name="MagnetometerMethod" command="SetMagnetometerMethod"
                         number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="None"/>
          <Entry value="1" text="MinMax"/>
          <Entry value="2" text="Ellipsoid"/>
        </EnumerationDomain>
        <Documentation>
          None: the magnetometer is not corrected. MinMax (the thesis): per axis the offset
          that centres the minimum and maximum on zero (hard iron only). Ellipsoid: a
          least-squares ellipsoid fit giving the offset and the symmetric 3x3 matrix that
          maps the ellipsoid onto a sphere (hard and soft iron). A degenerate fit leaves
          the sensor's magnetometer uncorrected, with a warning.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="FieldMagnitude" command="SetFieldMagnitude"
                            number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000"/>
        <Documentation>
          Magnitude of the local magnetic field in uT: the radius of the corrected sphere.
          0: automatic (Ellipsoid: the geometric mean of the semi-axes, so the matrix has
          determinant 1; MinMax: the mean distance of the samples from the offset).
        </Documentation>
        <Hints><Unit text="uT"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MinimumCoverage" command="SetMinimumCoverage"
                            number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>
          Coverage is the fraction of the 128 cells of an equal-area partition of the
          sphere (8 bands of equal height times 16 longitude sectors) that the corrected
          magnetometer directions visited. Below this fraction a warning names the sensor:
          the recording did not turn it through enough directions.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="GyroscopeBias" command="SetGyroscopeBias"
                         number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="None"/>
          <Entry value="1" text="AutoStill"/>
          <Entry value="2" text="TimeWindow"/>
        </EnumerationDomain>
        <Documentation>
          None: the gyroscope is not corrected. AutoStill: the zero offset is the mean over
          the first still period (at least MinimumStillDuration) found by the still
          detection. TimeWindow: the mean over GyroscopeWindow; the filter fails with an
          error naming the sensor and the measured motion when a sensor moved in it. On a
          live stream the calibration is redone on the rolling window at every update; a
          sensor whose window no longer holds a still period (or, for the magnetometer,
          enough directions) keeps what was found for it earlier in the session.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="GyroscopeWindow" command="SetGyroscopeWindow"
                            number_of_elements="2" default_values="0 2" panel_widget="imu_unit">
        <Documentation>
          Start and end of the still window (seconds, in the calibration recording's time)
          for GyroscopeBias TimeWindow.
        </Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="Accelerometer" command="SetAccelerometer"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="None"/>
          <Entry value="1" text="MultiPosition"/>
        </EnumerationDomain>
        <Documentation>
          None: the accelerometer is not corrected. Multi-position: every still period of
          the calibration recording is one orientation; the offset and per-axis scale that
          bring all their mean accelerations to the norm Gravity are fitted (at least 6
          orientations, each axis up and down).
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="StillWindow" command="SetStillWindow"
                            number_of_elements="1" default_values="0.5"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="60"/>
        <Documentation>
          Length (seconds) of the centred moving window of the still detection.
        </Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GyroscopeThreshold" command="SetGyroscopeThreshold"
                            number_of_elements="1" default_values="0.1"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>
          A sample is still when the window mean of the gyroscope norm is below this
          (rad/s; it includes the unknown bias, so keep it above any plausible bias) ...
        </Documentation>
        <Hints><Unit text="rad/s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AccelerometerThreshold" command="SetAccelerometerThreshold"
                            number_of_elements="1" default_values="0.1"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>
          ... and the window standard deviation of the accelerometer norm is below this
          (m/s^2; several times the accelerometer noise).
        </Documentation>
        <Hints><Unit text="m/s^2"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MinimumStillDuration" command="SetMinimumStillDuration"
                            number_of_elements="1" default_values="1"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="3600"/>
        <Documentation>
          Shortest still period (seconds) used for the gyroscope bias and as an
          accelerometer position.
        </Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Gravity" command="SetGravity"
                            number_of_elements="1" default_values="9.80665"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.1" max="100"/>
        <Documentation>
          Local gravity (m/s^2) the multi-position accelerometer fit normalises to.
        </Documentation>
        <Hints><Unit text="m/s^2"/></Hints>
      </DoubleVectorProperty>
      <StringVectorProperty name="CalibrationFile" command="SetCalibrationFile"
                            number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Hints>
          <FileChooser extensions="json" file_description="IMU calibration (JSON)"/>
        </Hints>
        <Documentation>
          A JSON calibration file (as written by SaveCalibrationFile) to apply instead of
          computing a calibration; the method properties and the Calibration input are
          then not used. A malformed file is an error naming the file and the JSON path.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="SaveCalibrationFile" command="SetSaveCalibrationFile"
                            number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Hints>
          <AcceptAnyFile/>
          <FileChooser extensions="json" file_description="IMU calibration (JSON)"/>
        </Hints>
        <Documentation>
          When set, the calibration used (computed or loaded) is written to this JSON file,
          keyed by tracked point, with every parameter, its unit and the method.
        </Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
