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

  <ProxyGroup name="writers">
    <WriterProxy name="MotionBIDSWriter"
                 class="vtkMotionBIDSWriter"
                 label="Motion-BIDS Writer">
      <Documentation
        long_help="Writes a motion table as one tracking system of a Motion-BIDS recording."
        short_help="Write a Motion-BIDS *_motion.tsv recording.">
        Writes *_motion.tsv, *_channels.tsv and *_motion.json (and a minimal
        dataset_description.json at the dataset root when the file lies in
        &lt;root&gt;/sub-&lt;label&gt;/[ses-&lt;label&gt;/]motion/ and the root has none). The file
        name must end in _motion.tsv and contain the task- and tracksys- entities. The time column
        is written as a LATENCY channel so that it round-trips exactly; n/a marks missing samples.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable" />
        </DataTypeDomain>
        <Documentation>
          A table following the project's data contract (a time column in seconds and
          &lt;point&gt;_&lt;TYPE&gt; arrays).
        </Documentation>
      </InputProperty>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            panel_visibility="never">
        <Documentation>
          The *_motion.tsv file to write, e.g. sub-01/motion/sub-01_task-walk_tracksys-imu_motion.tsv.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="TrackingSystemName"
                            command="SetTrackingSystemName"
                            number_of_elements="1"
                            default_values="">
        <Documentation>
          TrackingSystemName written to the sidecar when the table's field data has none
          (empty: the tracksys label of the file name).
        </Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="WriteDatasetDescription"
                         command="SetWriteDatasetDescription"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Write a minimal dataset_description.json (Name, BIDSVersion 1.9.0, DatasetType raw) at
          the dataset root when the file lies in a sub-&lt;label&gt;/[ses-&lt;label&gt;/]motion/
          folder and the root has none.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SignificantDigits"
                         command="SetSignificantDigits"
                         number_of_elements="1"
                         default_values="0">
        <IntRangeDomain name="range" min="0" max="17" />
        <Documentation>
          Significant digits of the written values. 0 (default) writes the shortest decimal
          form that reads back bit-identically (an exact round trip); 1 to 17 round to that
          many digits, e.g. 7 for compact files at a resolution far finer than any IMU or
          marker system has. The time (LATENCY) column is always written exactly.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <WriterFactory extensions="tsv" file_description="Motion-BIDS" />
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
