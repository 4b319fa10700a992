<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUMarkerAngles"
                 class="vtkIMUMarkerAngles"
                 label="IMU Marker Angles">
      <Documentation
        long_help="Joint angles from optical markers with the IMU skeleton's conventions (ISB and the thesis's included angle)."
        short_help="Joint angles from markers (thesis 30 markers, Plug-in-Gait lower / full body).">
        For a marker table (&lt;marker&gt;_POS in m, e.g. C3D Reader then IMU Gap Fill). Segment
        frames with X anterior, Y along the segment, Z to the subject's right, as IMU Skeleton's,
        from one of three marker sets. Thesis30: the thesis's 30 markers (toe, heel, malleoli,
        tibial condyles, trochanter, ASIS, PSIS, acromion, humeral epicondyles, styloids per
        side; C7, T10); knee, ankle, elbow and wrist centres at the marker midpoints.
        PlugInGaitLower (Vicon's Plug-in-Gait / Helen Hayes: LASI RASI LPSI RPSI or SACR, LTHI
        LKNE LTIB LANK LHEE LTOE and the right side) and PlugInGaitFull (adds C7 T10 CLAV STRN
        LSHO LELB LWRA LWRB and the right side): knee and ankle centres by Plug-in-Gait's chord
        from the thigh and tibia wands with the knee and ankle widths, elbow as a hinge from
        the elbow width, wrist at the wrist-bar midpoint. Hip centres by Harrington et al. 2007
        or Davis et al. 1991 (Plug-in-Gait's, from the leg length); shoulder 0.17 of the
        shoulder-marker width below it (Rab et al. 2002). Subject measures left at 0 are taken
        from the file (a C3D's PROCESSING group, as Vicon Nexus writes it), else the leg length
        from the markers and typical adult widths; the field data MarkerAnglesNotes says which.
        Output Angles: &lt;joint&gt;_JNTANG (ISB) and &lt;joint&gt;_included_JNTANG in degrees;
        output Centres: the joint centres as &lt;landmark&gt;_POS for a second stick figure (IMU
        Points From Table). A marker the set needs and the table lacks is an error naming it.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>A marker table.</Documentation>
      </InputProperty>
      <IntVectorProperty name="MarkerSet" command="SetMarkerSet" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Thesis30"/>
          <Entry value="1" text="PlugInGaitLower"/>
          <Entry value="2" text="PlugInGaitFull"/>
        </EnumerationDomain>
        <Documentation>The marker set: the thesis's 30 markers (its figure 1), Plug-in-Gait lower body (Helen Hayes) or full body.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="HipRegression" command="SetHipRegression" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Harrington"/>
          <Entry value="1" text="Davis"/>
        </EnumerationDomain>
        <Documentation>The hip joint centre regression: Harrington et al. 2007 (pelvis width and depth) or Davis et al. 1991 (leg length; Plug-in-Gait's).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="Mapping" command="SetMapping" number_of_elements="1" default_values="">
        <Documentation>The set's marker names to the file's labels, "asis_left=LASI, asis_right=RASI, c7=C7" or "LKNE=Matt:LKNE" (',' ';' or new lines); unlisted names are looked up as they are. Entries here override the mapping file's.</Documentation>
        <Hints>
          <Widget type="multi_line"/>
        </Hints>
      </StringVectorProperty>
      <StringVectorProperty name="MappingFile" command="SetMappingFile" number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Documentation>A text file of "set name=file label" lines ('#' starts a comment), e.g. a lab's label names for the chosen set.</Documentation>
        <Hints>
          <FileChooser extensions="txt map" file_description="Marker mapping"/>
        </Hints>
      </StringVectorProperty>
      <DoubleVectorProperty name="LegLength" command="SetLegLength" number_of_elements="2" default_values="0 0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1.5"/>
        <Documentation>Leg length, left and right (m; ASIS to medial malleolus) for the Davis hip centre; 0 = from the file, else from the markers.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="KneeWidth" command="SetKneeWidth" number_of_elements="2" default_values="0 0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="0.3"/>
        <Documentation>Knee width, left and right (m; Plug-in-Gait sets); 0 = from the file, else 0.10 m.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="AnkleWidth" command="SetAnkleWidth" number_of_elements="2" default_values="0 0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="0.3"/>
        <Documentation>Ankle width, left and right (m; Plug-in-Gait sets); 0 = from the file, else 0.07 m.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ElbowWidth" command="SetElbowWidth" number_of_elements="2" default_values="0 0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="0.3"/>
        <Documentation>Elbow width, left and right (m; Plug-in-Gait full body); 0 = from the file, else 0.07 m.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MarkerDiameter" command="SetMarkerDiameter" number_of_elements="1" default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="0.1"/>
        <Documentation>Marker diameter (m); 0 = from the file, else 0.014 m.</Documentation>
        <Hints><Unit text="m"/></Hints>
      </DoubleVectorProperty>
      <OutputPort name="Angles" index="0"/>
      <OutputPort name="Centres" index="1"/>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
