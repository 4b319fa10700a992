<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUOpticalComparison"
                 class="vtkIMUOpticalComparison"
                 label="IMU Optical Comparison">
      <Documentation
        long_help="Compares IMU joint angles with an optical system's: clap or cross-correlation sync, resampling, RMSE, Pearson r, range of motion, Bland-Altman."
        short_help="IMU against optical joint angles (the thesis's Table 1).">
        Input: the IMU joint angles (e.g. IMU Skeleton's JointAngles port) and the optical ones
        (&lt;joint&gt;_JNTANG in degrees, each with its own clock and rate). The clocks are
        aligned by the claps (the spike clapping causes in the elbows' flexion and the
        shoulders' elevation at the start and end of a trial: the thesis's way), by the
        cross-correlation of one joint angle, by a manual offset, or taken as shared (a hardware
        trigger); both are resampled to a common rate (the slower system's by default) over their
        overlap. Mean matching and a zero-phase low-pass of the IMU angles (the thesis: 4th order,
        1 Hz) are options, off by default and stated in the output. Output Metrics: one row per
        joint and component with RMSE, RMSE after removing the mean offset, Pearson r, range of
        motion of both, mean offset (IMU - optical), Bland-Altman bias and 95 % limits of
        agreement, and the lag (optical time = IMU time + lag); field data ComparisonSync says how
        it was found. Output Aligned: both angles on the common grid for plots. Tables with no
        overlap in time, or no clap to find, give an error saying so.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>The IMU joint angles.</Documentation>
      </InputProperty>
      <InputProperty name="Optical" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>The optical joint angles (same joint names).</Documentation>
      </InputProperty>
      <IntVectorProperty name="Synchronization" command="SetSynchronization" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Claps"/>
          <Entry value="1" text="CrossCorrelation"/>
          <Entry value="2" text="Manual"/>
          <Entry value="3" text="HardwareTrigger"/>
        </EnumerationDomain>
        <Documentation>How the two clocks are aligned: the claps at the start and end (mean of the two lags), the cross-correlation of SyncJoint's SyncComponent within MaximumLag, ManualOffset alone, or a shared start.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="SyncJoint" command="SetSyncJoint" number_of_elements="1" default_values="knee_right">
        <Documentation>Cross-correlation: the joint whose angle is correlated (without _JNTANG).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="SyncComponent" command="SetSyncComponent" number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0" max="2"/>
        <Documentation>Cross-correlation: the component of SyncJoint (0: flexion for hinges).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaximumLag" command="SetMaximumLag" number_of_elements="1" default_values="10" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Cross-correlation: the largest lag searched, in seconds (both signs).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ManualOffset" command="SetManualOffset" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <Documentation>Seconds added to the lag: the lag itself with Manual, a correction otherwise (optical time = IMU time + lag).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ResampleRate" command="SetResampleRate" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>The common rate in Hz; 0 takes the slower system's (the thesis: IMU 60 Hz, optics 100 Hz: 60 Hz).</Documentation>
        <Hints><Unit text="Hz"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="MeanMatching" command="SetMeanMatching" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Shift the IMU angles to the optical ones' mean, per component, before the metrics (the thesis did).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="IMULowPass" command="SetIMULowPass" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Zero-phase Butterworth low-pass of the IMU angles in Hz before the comparison (0: off; the thesis's post-filter: 1 Hz, 4th order).</Documentation>
        <Hints><Unit text="Hz"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="IMULowPassOrder" command="SetIMULowPassOrder" number_of_elements="1" default_values="4" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="12"/>
        <Documentation>Order of that low-pass.</Documentation>
      </IntVectorProperty>
      <OutputPort name="Metrics" index="0"/>
      <OutputPort name="Aligned" index="1"/>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
