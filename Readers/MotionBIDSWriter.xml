<ServerManagerConfiguration>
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
