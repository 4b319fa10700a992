<ServerManagerConfiguration>
  <!-- Properties shared by the proxies that model a body (IMUVirtualSubject, IMUSkeleton): written
       once here and inherited with base_proxygroup="imu_shared" base_proxyname="IMUBodyMeasures".
       Both classes have the same setters; the bounds are those of subject files (Core/include/imu/body/BodyModel.h). -->
  <ProxyGroup name="imu_shared">
    <Proxy name="IMUBodyMeasures">
      <DoubleVectorProperty name="BodyHeight" command="SetBodyHeight" number_of_elements="1" default_values="1.75" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0.3" max="3"/>
        <Documentation>Body height in m; segment lengths left at 0 are fractions of it from D. A. Winter, Biomechanics and Motor Control of Human Movement, 4th ed., Wiley 2009, Fig. 4.1 (pelvis width and foot derived from Winter's widths, see Core/include/imu/body/BodyModel.h).</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PelvisWidth" command="SetPelvisWidth" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, hip joint centre separation (default 0.105 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TrunkLength" command="SetTrunkLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, mid-hip to neck base (default 0.288 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ShoulderLength" command="SetShoulderLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, neck base to shoulder joint (default 0.1295 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="UpperArmLength" command="SetUpperArmLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, shoulder to elbow (default 0.186 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ForearmLength" command="SetForearmLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, elbow to wrist (default 0.146 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="HandLength" command="SetHandLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, wrist to finger tip (default 0.108 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ThighLength" command="SetThighLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, hip to knee (default 0.245 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ShankLength" command="SetShankLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, knee to ankle (default 0.246 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FootLength" command="SetFootLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, ankle to toe tip (default 0.114 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="HeadLength" command="SetHeadLength" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Segment length in m, neck base to head top (default 0.182 H); 0 takes Winter's fraction of BodyHeight. A negative value is an error.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
    </Proxy>
  </ProxyGroup>
</ServerManagerConfiguration>
