<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="TRCReader"
                 class="vtkTRCReader"
                 label="TRC Reader">
      <Documentation
        long_help="Reads an OpenSim / Motion Analysis .trc marker file into a table."
        short_help="Read a .trc marker file.">
        The output table has the file's Time column in seconds and one array &lt;marker&gt;_POS
        (x, y, z in m, converted from the header's Units: mm, cm or m) per marker; a marker not
        seen (an empty cell or NaN) is NaN. NumMarkers must match the marker names and NumFrames
        the data rows; a malformed file gives an error naming file, line and column, and an empty
        output. Output Points: the markers as points (name, valid) at the animation time, for the 3D
        view; IMU Points From Table on Markers draws lines between them.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The .trc file to read.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TimestepValues" information_only="1" repeatable="1">
        <TimeStepsInformationHelper/>
        <Documentation>The frames' times (s), at most 3000 of them advertised.</Documentation>
      </DoubleVectorProperty>
      <OutputPort name="Markers" index="0" />
      <OutputPort name="Points" index="1" />
      <Hints>
        <ReaderFactory extensions="trc TRC"
                       file_description="TRC marker file (*.trc)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
