<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="MotionBIDSReader"
                 class="vtkMotionBIDSReader"
                 label="Motion-BIDS Reader">
      <Documentation
        long_help="Reads one tracking system of a Motion-BIDS recording (BIDS 1.9, datatype motion) into a table."
        short_help="Read a Motion-BIDS *_motion.tsv recording.">
        Reads the *_motion.tsv of one tracking system together with its *_channels.tsv and
        *_motion.json (found by the BIDS naming and inheritance rules; either the motion.tsv or the
        channels.tsv may be opened). The output table has a time column in seconds (from a LATENCY
        channel, else sample index / SamplingFrequency) and one array per tracked point and type
        named &lt;point&gt;_&lt;TYPE&gt; (ACCEL m/s^2, GYRO rad/s, MAGN uT, ORNT quaternion w,x,y,z,
        POS m, JNTANG deg), converted to SI from the units of channels.tsv. Sidecar fields, units,
        the sampling frequency and the number of n/a samples per channel are in the field data.
        A malformed file gives an error naming file, line and column, and an empty output.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>
          The *_motion.tsv (or *_channels.tsv) file of the tracking system to read.
        </Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="tsv"
                       filename_patterns="*_motion.tsv *_channels.tsv"
                       file_description="Motion-BIDS motion (*_motion.tsv, *_channels.tsv)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
