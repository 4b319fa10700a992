<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="IMUButterworthFilter"
                 class="vtkIMUButterworthFilter"
                 label="IMU Butterworth Filter">
      <Documentation
        long_help="Butterworth low/high/band-pass or band-stop filtering (order 1-8, causal or zero-phase) of the selected signal arrays of an IMU table."
        short_help="Butterworth filtering of IMU signals.">
        Filters the selected arrays of a table of the project's data contract ('time' in
        seconds, arrays &lt;point&gt;_&lt;TYPE&gt;) component by component with a Butterworth
        filter built as second-order sections, exactly as scipy.signal.butter(N, Wn, btype,
        fs=fs, output='sos'). Causal mode is one pass (scipy sosfilt; the live-friendly mode).
        ZeroPhase mode is scipy sosfiltfilt with its default padding: an odd extension of
        3*(2*sections+1-min(#b2=0, #a2=0)) samples at each end, initial conditions
        sosfilt_zi scaled by the first padded sample (forward) and the last forward output
        (backward). In ZeroPhase mode Order is the order of each pass: the effective order is
        2*Order, the phase is zero and the cutoff is the -6 dB point. The thesis's
        post-processing "4th-order zero-lag Butterworth, 1 Hz" is Order 2, ZeroPhase, 1 Hz
        (2nd order run forward and backward, as usual in biomechanics); its incoming-data
        filter is Order 3, Causal, 5 Hz (the defaults). Non-finite samples (lost samples)
        split a channel into runs that are filtered separately; the gaps are kept. In
        ZeroPhase mode a run not longer than the padding is filtered with padlen = run
        length - 1. Other columns pass unchanged. Field data added: ButterworthFilter (what
        was done), ButterworthSOS (the sections) and FilterGaps_&lt;array&gt; (runs, gap samples,
        short runs per component). On a live stream (a window of a session: field data
        LiveStream = 1, LiveSessionId, LiveFirstSample, LiveSessionSamples) the filter is
        causal and incremental: the state of every channel is carried between updates, only
        the samples new since the last update are filtered and the earlier rows of the window
        come from the previous output, so every row equals filtering the whole session at
        once (scipy sosfilt). ZeroPhase needs the whole recording: on a live stream a warning
        is given once per session and the causal filter is used. The state restarts from the
        window's first row on a new session, changed parameters or arrays, a window that moved
        backwards or skipped unprocessed samples. LiveProcessedSamples in the output's field
        data counts the rows filtered in the update.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="row"/>
        <Documentation>
          A table with a 'time' column (seconds) and signal arrays named
          &lt;point&gt;_&lt;TYPE&gt;, e.g. the output of the Motion-BIDS reader.
        </Documentation>
      </InputProperty>
      <IntVectorProperty name="FilterType"
                         command="SetFilterType"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="LowPass"/>
          <Entry value="1" text="HighPass"/>
          <Entry value="2" text="BandPass"/>
          <Entry value="3" text="BandStop"/>
        </EnumerationDomain>
        <Documentation>
          Kind of filter. Band-pass and band-stop use CutoffFrequency as lower and
          CutoffFrequency2 as upper band edge.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Order"
                         command="SetOrder"
                         number_of_elements="1"
                         default_values="3">
        <IntRangeDomain name="range" min="1" max="8"/>
        <Documentation>
          Design order N (1 to 8) of one pass; band-pass and band-stop filters have 2N
          poles. In ZeroPhase mode the filter is applied twice (effective order 2N):
          the thesis's "4th-order zero-lag" filter is Order 2 in ZeroPhase mode.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CutoffFrequency"
                            command="SetCutoffFrequency"
                            number_of_elements="1"
                            default_values="5.0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Cutoff frequency in Hz (-3 dB point of one pass), the lower band edge for
          band-pass/band-stop. Must be above 0 and below half the sampling rate.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CutoffFrequency2"
                            command="SetCutoffFrequency2"
                            number_of_elements="1"
                            default_values="10.0">
        <DoubleRangeDomain name="range" min="0"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="FilterType"
                                   values="2 3"/>
        </Hints>
        <Documentation>
          Upper band edge in Hz for band-pass and band-stop filters (above
          CutoffFrequency, below half the sampling rate). Ignored otherwise.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Mode"
                         command="SetMode"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Causal"/>
          <Entry value="1" text="ZeroPhase"/>
        </EnumerationDomain>
        <Documentation>
          Causal: one forward pass (scipy sosfilt), usable on a live stream, with the
          filter's phase lag. ZeroPhase: forward and backward with odd edge padding
          (scipy sosfiltfilt defaults), no lag, squared magnitude (effective order
          2*Order, -6 dB at the cutoff); needs the whole recording.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="InitialState"
                         command="SetInitialState"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Zero"/>
          <Entry value="1" text="SteadyState"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Mode"
                                   value="0"/>
        </Hints>
        <Documentation>
          Start of a causal pass and of each run after a gap. Zero: from a zero state
          (scipy sosfilt(sos, x)), with a start-up transient. SteadyState: as if the first
          sample had always been there (sosfilt(sos, x, zi=sosfilt_zi(sos)*x[0])), no
          transient from 0 to e.g. gravity.
        </Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="Types"
                            command="SetTypes"
                            number_of_elements="1"
                            default_values="ACCEL GYRO MAGN">
        <Documentation>
          Signal types to filter when no array is selected below: every array named
          &lt;point&gt;_&lt;TYPE&gt; with TYPE in this list (separated by spaces or commas).
        </Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="SelectedArrays"
                            command="AddSelectedArray"
                            clean_command="ClearSelectedArrays"
                            repeat_command="1"
                            number_of_elements_per_command="1"
                            number_of_elements="0"
                            animateable="0">
        <ArrayListDomain name="array_list" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Hints>
          <NoDefault/>
        </Hints>
        <Documentation>
          Arrays to filter. When this list is not empty it replaces Types; the 'time'
          column is never filtered.
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="SamplingFrequency"
                            command="SetSamplingFrequency"
                            number_of_elements="1"
                            default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Sampling rate in Hz. 0 takes the table's field-data SamplingFrequency, or
          else derives it from a uniformly sampled time column (an irregular one is an
          error).
        </Documentation>
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
