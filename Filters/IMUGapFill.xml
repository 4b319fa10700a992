<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUGapFill"
                 class="vtkIMUGapFill"
                 label="IMU Gap Fill">
      <Documentation
        long_help="Fills occluded-marker gaps in an optical marker table: rigid body from three markers of the same segment, else cubic spline; reports per marker what was filled."
        short_help="Fill marker gaps (rigid body, cubic spline).">
        For a table of marker trajectories (&lt;marker&gt;_POS, NaN where the marker was not
        seen; e.g. from the C3D or TRC reader). A gap of at most MaximumGap seconds is filled
        by the rigid motion of three or more other markers of the marker's cluster that are
        seen through the gap (least squares rigid transform from the nearest frame where the
        marker and they are seen; exact for markers on one rigid segment), else by the
        not-a-knot cubic spline through SplineSupport seen samples on each side (the end
        condition of scipy.interpolate.CubicSpline). Longer gaps, gaps at the start or end
        and gaps no method can fill stay NaN. The field data GapFillReport says per marker
        how many gaps and samples each method filled and what was left and why.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>A marker table (the contract: time in s, &lt;marker&gt;_POS in m).</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="MaximumGap" command="SetMaximumGap" number_of_elements="1" default_values="0.2" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Longest gap filled, in seconds (longer ones stay NaN: interpolating through a long occlusion invents motion).</Documentation>
        <Hints><Unit text="s"/></Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="RigidBody" command="SetRigidBody" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Fill from the rigid motion of three or more markers of the same cluster (tried first).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Spline" command="SetSpline" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Fill by the cubic spline where no rigid fill is possible.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SplineSupport" command="SetSplineSupport" number_of_elements="1" default_values="10" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="1000"/>
        <Documentation>Seen samples the spline uses on each side of a gap.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="Clusters" command="SetClusters" number_of_elements="1" default_values="">
        <Documentation>Markers on one segment each: names separated by spaces or commas, clusters by semicolons or new lines, e.g. "LASI RASI LPSI RPSI; LTHI LKNE LKNM LTH1".</Documentation>
        <Hints>
          <Widget type="multi_line"/>
        </Hints>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
