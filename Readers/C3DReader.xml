<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="C3DReader"
                 class="vtkC3DReader"
                 label="C3D Reader">
      <Documentation
        long_help="Reads a C3D file (optical motion capture: Vicon, Qualisys, Motion Analysis, BTS, Optotrak, ...): markers and analog channels."
        short_help="Read a C3D file.">
        Output Markers: a table with a time column in seconds ((frame - 1) / POINT:RATE, from the
        file's first frame) and one array &lt;label&gt;_POS (x, y, z in m, converted from
        POINT:UNITS) per 3D point; a point not seen in a frame (negative residual) is NaN there.
        Output Analog: the analog channels at their own rate (ANALOG:RATE), one array
        &lt;label&gt;_MISC per channel, scaled by ANALOG:SCALE, OFFSET and GEN_SCALE, in its
        ANALOG:UNITS. Field data: rates, first frame, units, processor format (Intel, DEC, MIPS),
        storage (integer or float) and the events (C3DEvents: context|label|time;...). The parser
        is the project's own (no packaged library reads C3D). A truncated or inconsistent file
        gives an error naming the file and what is wrong, and empty outputs. Output Points: the
        markers as points (name, valid) at the animation time, for the 3D view; IMU Points From
        Table on Markers draws lines between them.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The .c3d file to read.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TimestepValues" information_only="1" repeatable="1">
        <TimeStepsInformationHelper/>
        <Documentation>The frames' times (s), at most 3000 of them advertised.</Documentation>
      </DoubleVectorProperty>
      <OutputPort name="Markers" index="0" />
      <OutputPort name="Analog" index="1" />
      <OutputPort name="Points" index="2" />
      <Hints>
        <ReaderFactory extensions="c3d C3D"
                       file_description="C3D motion capture (*.c3d)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
