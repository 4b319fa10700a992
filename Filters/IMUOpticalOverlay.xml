<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUOpticalOverlay"
                 class="vtkIMUOpticalOverlay"
                 label="IMU Optical Overlay">
      <Documentation
        long_help="The optical stick figure in the IMU skeleton's frame and clock, to draw both in one 3D view."
        short_help="Optical joint centres in the IMU frame.">
        Input: the optical joint centres (IMU Marker Angles' Centres port, in the lab's frame) and,
        as IMU, the IMU skeleton's (IMU Skeleton's JointCentres port). The lab's vertical (Auto:
        the axis nearest the mean pelvis-to-neck direction) is turned onto the IMU's z (up), then
        a turn about the vertical and a shift are fitted by least squares over every landmark
        both hold (Constant), or the optical pelvis is put on the IMU pelvis at every sample
        (PelvisPerFrame, the default: the IMU skeleton's pelvis does not travel). The clocks:
        optical time = IMU time + Lag, or the lag IMU Optical Comparison found when its Metrics
        output is connected as Comparison. Output: the optical landmarks in the IMU frame on the
        IMU clock; field data OverlayHeadingDeg, OverlayVertical, OverlayRMS (the distance of the
        two systems' landmarks after the fit), OverlayNotes. Show it with IMU Points From Table
        (the same Segments as the IMU skeleton) in the skeleton's view.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>The optical joint centres (IMU Marker Angles, Centres).</Documentation>
      </InputProperty>
      <InputProperty name="IMU" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>The IMU skeleton's joint centres (IMU Skeleton, JointCentres).</Documentation>
      </InputProperty>
      <InputProperty name="Comparison" command="SetInputConnection" port_index="2">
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
        <Documentation>Optional: IMU Optical Comparison's Metrics, whose lag is then used.</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="Lag" command="SetLag" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <Documentation>Seconds, optical time = IMU time + Lag (without a Comparison input).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="LabVertical" command="SetLabVertical" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Auto"/>
          <Entry value="1" text="+X"/>
          <Entry value="2" text="+Y"/>
          <Entry value="3" text="+Z"/>
          <Entry value="4" text="-X"/>
          <Entry value="5" text="-Y"/>
          <Entry value="6" text="-Z"/>
        </EnumerationDomain>
        <Documentation>The lab's up axis; Auto finds it from the landmarks.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Anchor" command="SetAnchor" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="PelvisPerFrame"/>
          <Entry value="1" text="Constant"/>
        </EnumerationDomain>
        <Documentation>PelvisPerFrame: the optical pelvis on the IMU pelvis at every sample; Constant: one turn and shift for the trial.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
