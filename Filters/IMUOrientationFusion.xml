<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUOrientationFusion"
                 class="vtkIMUOrientationFusion"
                 label="IMU Orientation Fusion">
      <Documentation
        long_help="Estimates the orientation of every sensor (quaternion, sensor-to-earth) from its gyroscope, accelerometer and optional magnetometer."
        short_help="Sensor orientation from gyroscope, accelerometer and magnetometer.">
        Adds &lt;point&gt;_ORNT (4 components w, x, y, z: unit quaternion, sensor-to-earth)
        for every tracked point with &lt;point&gt;_ACCEL (m/s^2) and &lt;point&gt;_GYRO (rad/s)
        and an optional &lt;point&gt;_MAGN. With the magnetometer the earth frame is
        East-North-Up; without it z is up and the heading starts at 0. Methods:
        Trust (Hahn &amp; Marr 2017, the thesis, ch. III): per sample the previous estimate
        turned by the trapezoidal integral of the gyroscope (A) and the orientation from this
        sample's accelerometer and magnetometer alone (B) are combined by slerp from B to A
        by the mean of a gyroscope trust (per axis a quadratic in the rate: 0 at rest, 1 at
        most, 0.5 at the full-scale rate) and the accelerometer trust of the thesis's
        equation (1), 1 - 1/(1 + |1 - |a|/g|)^20. Madgwick (2010): gradient-descent
        correction of the gyroscope integral with gain beta. Mahony (2008): the explicit
        complementary filter, a proportional-integral correction (Kp, Ki) that also
        estimates the gyroscope bias (clipped to 2 deg/s per axis), the magnetometer
        correcting the heading only. VQF (after Laidig and Seel, Information Fusion 2023):
        gyroscope strapdown in an almost-inertial frame, low-passed accelerometer
        inclination correction, separate magnetometer heading correction with
        magnetic-disturbance rejection, rest detection and gyroscope-bias estimation;
        causal, for live streams. VQF offline: the same with forward and backward passes
        and zero-phase smoothing (uses the future as well as the past), for recorded
        trials. Default picks VQF offline for a recorded trial and VQF when the input's
        field data marks a live stream (LiveStream = 1). Lost samples (NaN) give NaN
        orientation rows; the estimate holds through the gap and recovers after it.
        Non-uniform time stamps use the actual time step. A point without GYRO is skipped
        with a warning; a point without ACCEL is an error. The method used is in the
        field data (OrientationMethod). On a live stream (a window of a session: field data
        LiveStream = 1, LiveSessionId, LiveFirstSample, LiveSessionSamples) the fusion is
        incremental: each point's estimate is carried between updates, only the samples new
        since the last update are fused, the earlier rows of the window come from the
        previous output, so every row equals fusing the whole session at once. VQF offline
        is replaced by online VQF there (with a warning). The state restarts from the
        window's first row on a new session, changed parameters or points, a window that
        moved backwards or skipped unprocessed samples. LiveProcessedSamples in the output's
        field data counts the rows fused in the update.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>
          A trial: a table with a 'time' column (seconds, increasing) and per tracked point
          &lt;point&gt;_ACCEL (m/s^2), &lt;point&gt;_GYRO (rad/s) and optionally
          &lt;point&gt;_MAGN (any unit), 3 components each.
        </Documentation>
      </InputProperty>
      <IntVectorProperty name="Method" command="SetMethod" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Default"/>
          <Entry value="1" text="Trust"/>
          <Entry value="2" text="Madgwick"/>
          <Entry value="3" text="Mahony"/>
          <Entry value="4" text="VQF"/>
          <Entry value="5" text="VQFOffline"/>
        </EnumerationDomain>
        <Documentation>
          Default: VQF offline for a recorded trial, VQF (online) for a live stream.
          Trust: the thesis's algorithm (slerp between the gyroscope prediction and the
          accelerometer/magnetometer orientation by the trust). Madgwick: gradient descent
          (MadgwickBeta). Mahony: proportional-integral complementary filter with gyroscope
          bias (MahonyKp, MahonyKi). VQF: causal filter with bias estimation, rest detection
          and magnetic-disturbance rejection (VQF* properties). VQF offline: the same
          smoothed forwards and backwards over the whole trial.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="UseMagnetometer" command="SetUseMagnetometer" number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Use &lt;point&gt;_MAGN where the table has it (9D: heading from the magnetometer,
          earth frame East-North-Up). Off, or for points without MAGN: 6D (z up, heading
          from the gyroscope only, starting at 0). MagnetometerUse decides per sensor.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MagnetometerUse" command="SetMagnetometerUse" number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic"/>
          <Entry value="1" text="Always"/>
          <Entry value="2" text="Never"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="UseMagnetometer" value="1"/>
        </Hints>
        <Documentation>
          Which sensors' magnetometers are fused (with UseMagnetometer on). Automatic: per
          sensor from the recorded trial, only where the field is the earth's: its magnitude
          is steady (relative spread at most MagnetometerMaxNormSpread), its dip (the angle
          between the field and the horizontal plane, gravity from the accelerometer over the
          still-ish samples) is steady (spread at most MagnetometerMaxDipSpread) and agrees
          with the other sensors' (within MagnetometerMaxDipDeviation of their median); a
          sensor near steel or a magnet, or with an uncalibrated hard iron, fails and is fused
          6D, and one warning names it. On a live stream the check needs the whole trial:
          Automatic fuses every magnetometer there. Always: every magnetometer. Never: none
          (6D). The field data MagnetometerUse (point, decision) gives per sensor whether it
          was used, with the figures, and why not.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MagnetometerMaxNormSpread" command="SetMagnetometerMaxNormSpread"
                            number_of_elements="1" default_values="0.04"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.001" max="1"/>
        <Documentation>
          Automatic magnetometer use: the largest relative spread of the field magnitude over
          the trial, (P95 - P5) / 3.29 / median (the standard deviation for normal values).
          0.04: calibrated sensors in the earth's field give 0.7 % (virtual subject) to 2.3 %
          (the real BROAD trials without a magnet); a foot moving over a disturbed floor 7.5 %,
          a magnet on the sensor 18 %.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagnetometerMaxDipSpread" command="SetMagnetometerMaxDipSpread"
                            number_of_elements="1" default_values="10.0"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="90"/>
        <Documentation>
          Automatic magnetometer use: the largest spread (degrees, (P95 - P5) / 3.29) of the
          dip over the still-ish samples (rate at most 0.5 rad/s, |a| within 3 % of g). 10: the
          earth's field gives up to 1.2 (virtual subject standing) and 2.0 degrees (BROAD), but
          up to 8.0 on arms swinging in walking, whose still-ish samples are not free of
          acceleration; a disturbed foot is caught by MagnetometerMaxDipDeviation.
        </Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MagnetometerMaxDipDeviation"
                            command="SetMagnetometerMaxDipDeviation"
                            number_of_elements="1" default_values="5.0"
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="180"/>
        <Documentation>
          Automatic magnetometer use: the largest distance (degrees) of a sensor's median dip
          from the median over the trial's sensors (compared when at least 3 sensors have a
          judged dip). Catches a field that is disturbed but steady (a foot standing on a
          steel floor). 5: calibrated sensors in one room agree within 1.6 degrees (virtual
          subject); the feet in a 40 uT disturbance are 20 degrees off.
        </Documentation>
        <Hints><Unit text="deg"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GyroFullScale" command="SetGyroFullScale" number_of_elements="1"
                            default_values="2000" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="1" max="100000"/>
        <Documentation>
          Full-scale range of the gyroscopes in deg/s (Trust method: the rate at which the
          gyroscope trust is 0.5).
        </Documentation>
        <Hints><Unit text="deg/s"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="1"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MadgwickBeta" command="SetMadgwickBeta" number_of_elements="1"
                            default_values="0.12" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="10"/>
        <Documentation>
          Madgwick's gain beta (rad/s): the rate of the gradient-descent correction. 0.12 is
          the best common value over the BROAD benchmark according to its authors.
        </Documentation>
        <Hints><Unit text="rad/s"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="2"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MahonyKp" command="SetMahonyKp" number_of_elements="1"
                            default_values="0.7" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>
          Mahony's proportional gain Kp (rad/s) of the correction towards the measured
          gravity direction and (about the vertical only) the field direction. Default 0.7
          with Ki 0.3: the best pair over the 8 BROAD trials (9.35 degrees mean, 10.41 by
          leave-one-out) among those not worse on the virtual subject than the former
          defaults.
        </Documentation>
        <Hints><Unit text="rad/s"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="3"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MahonyKi" command="SetMahonyKi" number_of_elements="1"
                            default_values="0.3" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>
          Mahony's integral gain Ki (rad/s^2): the rate of the gyroscope-bias estimate; 0
          disables it. The estimate is clipped to 2 deg/s per axis (anti-windup: without
          the clip, seconds of linear acceleration or a magnet wound it up to tens of deg/s
          and the filter diverged).
        </Documentation>
        <Hints><Unit text="rad/s^2"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="3"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="VQFTauAcc" command="SetVQFTauAcc" number_of_elements="1"
                            default_values="3.0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="1000"/>
        <Documentation>
          VQF: time constant (s) of the accelerometer low-pass and inclination correction.
          Longer suppresses accelerations better but follows gyroscope errors more slowly.
        </Documentation>
        <Hints><Unit text="s"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="0 4 5"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="VQFTauMag" command="SetVQFTauMag" number_of_elements="1"
                            default_values="9.0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.01" max="1000"/>
        <Documentation>
          VQF: time constant (s) of the magnetometer heading correction.
        </Documentation>
        <Hints><Unit text="s"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="0 4 5"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="VQFRestBiasEstimation" command="SetVQFRestBiasEstimation"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          VQF: estimate the gyroscope bias while the sensor is detected at rest.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="0 4 5"/>
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="VQFMotionBiasEstimation" command="SetVQFMotionBiasEstimation"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          VQF: estimate the gyroscope bias in motion from the inclination correction.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="0 4 5"/>
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="VQFMagDisturbanceRejection" command="SetVQFMagDisturbanceRejection"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          VQF: detect magnetic disturbances (field norm and dip away from the reference) and
          suspend the heading correction while they last.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Method" values="0 4 5"/>
        </Hints>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
