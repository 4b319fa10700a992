<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUPointsFromTable"
                 class="vtkIMUPointsFromTable"
                 label="IMU Points From Table">
      <Documentation
        long_help="Tracked-point positions (the table's &lt;name&gt;_POS arrays) at the current time, as points and line segments."
        short_help="Positions of tracked points at the current time.">
        Turns a table of the project's data contract (a 'time' column in seconds and
        3-component position arrays named &lt;name&gt;_POS, metres) into poly data with one
        point per position array, placed at the current animation time. Between two
        samples positions are interpolated linearly; before the first and after the last
        sample they are clamped. Point data: 'name' (the &lt;name&gt; part) and 'valid' (0
        when a sample used is NaN; such a point is placed at the nearest finite earlier
        sample, or the origin, and has no vertex cell). One vertex per valid point and
        one line per Segments pair whose two points are valid. The time range comes from
        the time column; the input's field data is passed on.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <Documentation>
          A table with a 'time' column (seconds, non-decreasing) and &lt;name&gt;_POS arrays
          (3 components, metres), e.g. the output of a reader or of a kinematics filter.
        </Documentation>
      </InputProperty>
      <StringVectorProperty name="Segments"
                            command="SetSegments"
                            number_of_elements="1"
                            default_values="">
        <Documentation>
          Line segments to draw between points, as comma-separated pairs of point names
          (without the suffix) joined by a colon, e.g.
          "hip_left:knee_left,knee_left:ankle_left". A line is drawn when both points
          exist and are valid at the current time; unknown names are reported once in a
          warning. Empty: no lines.
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="PointSuffix"
                            command="SetPointSuffix"
                            number_of_elements="1"
                            default_values="_POS">
        <Documentation>
          Suffix of the position arrays; the rest of the array name becomes the point's
          name. Arrays with this suffix must have 3 components.
        </Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="MaximumTimeSteps"
                         command="SetMaximumTimeSteps"
                         number_of_elements="1"
                         default_values="3000"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0"/>
        <Documentation>
          At most this many time steps are advertised to the animation (the time column
          decimated evenly, first and last kept); any time inside the range can still be
          shown. Long lists slow every pipeline update and bloat state files.
          0 advertises only the time range.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="TimestepValues"
                            information_only="1"
                            repeatable="1">
        <TimeStepsInformationHelper/>
        <Documentation>
          The advertised time steps (seconds): the input's time column, decimated to at
          most MaximumTimeSteps entries.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="TimeRange"
                            information_only="1">
        <TimeRangeInformationHelper/>
        <Documentation>
          First and last entry of the input's time column (seconds).
        </Documentation>
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
