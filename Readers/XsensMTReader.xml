<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="XsensMTReader"
                 class="vtkXsensMTReader"
                 label="Xsens MT Reader">
      <Documentation
        long_help="Reads an Xsens MT Manager / MT Software Suite trial (one .txt export per sensor) into a motion table."
        short_help="Read Xsens MT Manager .txt exports.">
        Open any one sensor file of a trial: the reader takes every .txt file in its folder
        with the same name prefix (MT_012005D6_009-001_00B421E6.txt: prefix MT_012005D6_009-001,
        device id 00B421E6), as MT Manager writes an MTw Awinda recording. Every delimiter MT
        Manager writes (tab, comma, semicolon, space), the old (Update Rate) and the 2022
        (General information) header. The packet counter is the shared clock: files that start
        or stop at other packets are aligned by it, lost packets stay as empty (NaN) rows and a
        counter wrap-around is undone. The output: a time column (s) and per sensor
        &lt;point&gt;_ACCEL (m/s^2), _GYRO (rad/s), _MAGN (a.u.), _ORNT (w, x, y, z, sensor to
        ENU earth; from Quat_q0..q3, else Mat[i][j], else Roll/Pitch/Yaw; NED and NWU turned to
        ENU) and _MISC (free acceleration), as far as the files have them. Orientations go to
        IMU Skeleton directly, raw signals through IMU Orientation Fusion. Columns the reader
        does not know are listed in a warning and in the field data (XsensUnknownColumns).
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>
          Any one sensor file (*.txt) of the trial.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="MappingFile"
                            command="SetMappingFile"
                            number_of_elements="1"
                            default_values="">
        <FileListDomain name="files" />
        <Hints>
          <FileChooser extensions="xml txt" file_description="Sensor mapping (OpenSense XML or id=point text)" />
        </Hints>
        <Documentation>
          Device ids to tracked points: a text file of id=point lines (# comments), or
          OpenSense's XsensDataReaderSettings XML (myIMUMappings.xml; its pelvis_imu,
          femur_r_imu, ... become pelvis, upper_leg_right, ...). Empty: sensors are named by
          their device id. A line naming a sensor not in the trial or an unknown tracked point
          is an error naming that line.
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="SamplingRate"
                            command="SetSamplingRate"
                            number_of_elements="1"
                            default_values="0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0" max="1000000" />
        <Documentation>
          The sampling rate in Hz; 0: the header's Update Rate, else the SampleTimeFine steps.
          The 2022 exports have no rate line: give it here when they have no SampleTimeFine.
        </Documentation>
        <Hints><Unit text="Hz" used="SamplingFrequency" port="0"/></Hints>
      </DoubleVectorProperty>
      <Hints>
        <ReaderFactory extensions="txt"
                       file_description="Xsens MT Manager export (*.txt)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
