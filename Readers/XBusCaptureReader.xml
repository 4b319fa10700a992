<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="XBusCaptureReader"
                 class="vtkXBusCaptureReader"
                 label="XBus Capture Reader">
      <Documentation
        long_help="Reads a raw XBus capture (*.xbuscap) of a live base-station session into a motion table."
        short_help="Read a raw XBus capture (*.xbuscap).">
        A capture keeps the bytes exactly as each Xsens device sent them over XBus, with their
        arrival times, as the live base-station source records them. The reader decodes them through
        the same XBus parser, MTData2 decoder and packet-counter row assembler as the live stream, so
        the table equals what the live session produced: a time column (row / sampling frequency) and
        &lt;point&gt;_ACCEL (m/s^2), &lt;point&gt;_GYRO (rad/s), &lt;point&gt;_MAGN (the capture's
        unit, a.u. for XBus devices) and &lt;point&gt;_ORNT (quaternion w,x,y,z, sensor to ENU) when
        the devices sent orientation. Samples lost by the packet counters are empty (NaN), never
        invented. The field data carries the decoder counters per device (bad checksums,
        truncated or unknown messages, malformed data) and the assembler's gaps. A capture cut off
        by a kill is read up to its last whole record with a warning; a file that is not a capture
        gives an error naming the file and byte offset, and an empty output.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>
          The *.xbuscap capture file to read.
        </Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="xbuscap"
                       file_description="XBus raw capture (*.xbuscap)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
