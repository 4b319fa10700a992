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
        (2nd order run forward and backward, as usual in biomechanics). Its incoming-data
        filter, 3rd order, 5 Hz, causal on ACCEL, GYRO and MAGN, is Preset Thesis. The
        default (Preset Default with the default properties) is a 3rd-order 15 Hz causal
        low-pass on ACCEL and MAGN only. The gyroscope is not low-passed: the angular rate
        of human motion reaches well above 5 Hz (real walking, the qmt recording: 36 % of the
        shank and 75 % of the thigh gyroscopes' energy lies above 5 Hz) and fusion integrates
        the rate, so what a low-pass removes there is rotation that really happened; in front
        of fusion the thesis's filter bends that recording's walking right knee from -2 to
        -23 degrees (-38 zero-phase). 15 Hz for ACCEL and MAGN keeps segment motion and
        delays them against the gyroscope by 21 ms instead of 64 ms at 5 Hz: walking knee
        and hip extremes stay within 2.4 degrees of the unfiltered ones (5 Hz: 6 degrees;
        Benchmarks/bench_butterworth_gait.py). Non-finite samples (lost samples)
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
      <IntVectorProperty name="Preset"
                         command="SetPreset"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Default"/>
          <Entry value="1" text="Thesis (5 Hz on ACCEL, GYRO, MAGN)"/>
        </EnumerationDomain>
        <Documentation>
          Default: the filter the properties below describe; their defaults are a
          3rd-order 15 Hz causal low-pass on ACCEL and MAGN, leaving the gyroscope alone
          (low-passing the angular rate removes rotation the body made and, through the
          integration in fusion, bends orientations and joint angles). Thesis: the
          thesis's (Hahn and Marr 2017) incoming-data filter, a 3rd-order 5 Hz causal
          low-pass on ACCEL, GYRO and MAGN, whatever FilterType, Order, CutoffFrequency,
          Mode, Types and SelectedArrays say (InitialState and SamplingFrequency still
          apply); in pvpython Preset = 1 or 'Thesis (5 Hz on ACCEL, GYRO, MAGN)'.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="FilterType"
                         command="SetFilterType"
                         number_of_elements="1"
                         default_values="0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Preset"
                                   value="0"/>
        </Hints>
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
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Preset"
                                   value="0"/>
        </Hints>
        <Documentation>
          Design order N (1 to 8) of one pass; band-pass and band-stop filters have 2N
          poles. In ZeroPhase mode the filter is applied twice (effective order 2N):
          the thesis's "4th-order zero-lag" filter is Order 2 in ZeroPhase mode.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="CutoffFrequency"
                            command="SetCutoffFrequency"
                            number_of_elements="1"
                            default_values="15.0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Hints><Unit text="Hz"/>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Preset"
                                   value="0"/>
        </Hints>
        <Documentation>
          Cutoff frequency in Hz (-3 dB point of one pass), the lower band edge for
          band-pass/band-stop. Must be above 0 and below half the sampling rate. Default
          15 Hz: above the content of segment motion, low enough to take the impact peaks off
          the accelerometer; lower it for sampling rates of 30 Hz or less. The thesis's 5 Hz
          is Preset Thesis.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CutoffFrequency2"
                            command="SetCutoffFrequency2"
                            number_of_elements="1"
                            default_values="20.0" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Hints><Unit text="Hz"/>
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
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Preset"
                                   value="0"/>
        </Hints>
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
                            default_values="ACCEL MAGN">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Preset"
                                   value="0"/>
        </Hints>
        <Documentation>
          Signal types to filter when no array is selected below: every array named
          &lt;point&gt;_&lt;TYPE&gt; with TYPE in this list (separated by spaces or commas).
          Default ACCEL MAGN: the gyroscope is not low-passed (add GYRO, or choose Preset
          Thesis, for the thesis's filter on all three).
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
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="Preset"
                                   value="0"/>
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
                            panel_visibility="advanced" panel_widget="imu_unit">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Sampling rate in Hz. 0 takes the table's field-data SamplingFrequency, or
          else derives it from a uniformly sampled time column (an irregular one is an
          error).
        </Documentation>
        <Hints><Unit text="Hz" used="SamplingFrequencyUsed" port="0"/></Hints>
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="IMU Motion Capture"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
