<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUMarkerAngles"
                 class="vtkIMUMarkerAngles"
                 label="IMU Marker Angles">
      <Documentation
        long_help="Joint angles from optical markers with the IMU skeleton's conventions (ISB and the thesis's included angle)."
        short_help="Joint angles from markers (thesis 30-marker set).">
        For a marker table (&lt;marker&gt;_POS in m, e.g. C3D Reader then IMU Gap Fill). Segment
        frames from the thesis's 30 markers (toe, heel, malleoli, tibial condyles, trochanter,
        ASIS, PSIS, acromion, humeral epicondyles, styloids per side; C7, T10) with X anterior,
        Y along the segment, Z to the subject's right, as IMU Skeleton's; joint centres: hip by
        Harrington et al. 2007 from the pelvis markers, shoulder 0.17 of the acromion width
        below the acromion (Rab et al. 2002), knee, ankle, elbow and wrist at the marker
        midpoints. Output Angles: &lt;joint&gt;_JNTANG (ISB) and &lt;joint&gt;_included_JNTANG in
        degrees for trunk, shoulders, elbows, hips, knees and ankles (no wrist: the set has no
        hand markers); output Centres: the joint centres as &lt;landmark&gt;_POS for a second stick
        figure (IMU Points From Table). A marker the set needs and the table lacks is an error
        naming it.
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
        </EnumerationDomain>
        <Documentation>The marker set: the thesis's 30 markers (its figure 1).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="Mapping" command="SetMapping" number_of_elements="1" default_values="">
        <Documentation>The set's marker names to the file's labels, "asis_left=LASI, asis_right=RASI, c7=C7" (',' ';' or new lines); unlisted names are looked up as they are.</Documentation>
        <Hints>
          <Widget type="multi_line"/>
        </Hints>
      </StringVectorProperty>
      <OutputPort name="Angles" index="0"/>
      <OutputPort name="Centres" index="1"/>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
