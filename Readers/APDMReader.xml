<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="APDMReader"
                 class="vtkAPDMReader"
                 label="APDM Reader">
      <Documentation
        long_help="Reads an APDM Opal CSV export (Motion Studio, Mobility Lab) into a motion table."
        short_help="Read APDM Opal CSV exports.">
        APDM's native HDF5 (.h5: /Sensors/&lt;id&gt;/Accelerometer, Gyroscope, Magnetometer and Time,
        the label from Configuration's Label 0, /Processed/&lt;id&gt;/Orientation) and both CSV layouts
        APDM writes: the labelled one (Test Name, Sample Rate, columns
        Time,&lt;sensor&gt;/&lt;quantity&gt;/&lt;axis&gt; and a units line) and Format=7 (a line of
        sensor ids and labels, a quantity line, an axis line; time in microseconds). The output: a
        time column (s) and per sensor &lt;point&gt;_ACCEL (m/s^2; g converted), _GYRO (rad/s;
        deg/s converted), _MAGN (uT) and _ORNT (w, x, y, z, sensor to ENU earth, turned from APDM's
        north-west-up). Samples missing from the time grid are empty (NaN) rows. Temperature and
        pressure are not read; other unknown columns are listed in a warning and the field data
        (APDMUnknownColumns). Orientations go to IMU Skeleton directly, raw signals through IMU
        Orientation Fusion.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The APDM recording (*.h5) or CSV export (*.csv).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="MappingFile"
                            command="SetMappingFile"
                            number_of_elements="1"
                            default_values="">
        <FileListDomain name="files" />
        <Hints>
          <FileChooser extensions="xml txt" file_description="Sensor mapping (OpenSense XML or label=point text)" />
        </Hints>
        <Documentation>
          Sensor labels (or Format=7 ids) to tracked points: label=point lines (# comments) or
          OpenSense's APDMDataReaderSettings XML. Empty: APDM's labels as tracked points (Lumbar:
          pelvis, Sternum or Chest: sternum, Right Ankle: lower_leg_right, Right Foot: foot_right,
          Right Wrist: forearm_right, ...), else the label in lower case. A line naming a sensor
          not in the file or an unknown tracked point is an error naming that line.
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="SamplingRate"
                            command="SetSamplingRate"
                            number_of_elements="1"
                            default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000000" />
        <Documentation>The sampling rate in Hz; 0: the file's Sample Rate, else from the time steps.</Documentation>
        <Hints><Unit text="Hz" used="SamplingFrequency" port="0"/></Hints>
      </DoubleVectorProperty>
      <Hints>
        <ReaderFactory extensions="csv h5"
                       file_description="APDM Opal recording (*.h5, *.csv)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
