<ServerManagerConfiguration>
  <ProxyGroup name="writers">
    <WriterProxy name="BVHWriter"
                 class="vtkBVHWriter"
                 label="BVH Writer">
      <Documentation
        long_help="Writes the skeleton's motion (IMU Skeleton's JointCentres output) as Biovision Hierarchy (*.bvh) for animation tools."
        short_help="Write the skeleton's motion as BVH.">
        Select IMU Skeleton's JointCentres output and save it as .bvh. The hierarchy is the body
        model's chain from the pelvis (ROOT at the mid-hip): thigh, shank, foot; thorax, head,
        scapula, upper arm, forearm, hand, with End Sites at the toes, fingers and head top, offsets
        from the segment lengths; segments without a sensor are left out. One frame per sample
        (Frame Time = 1 / rate), rotations Z X Y in degrees. BVH is y up: x East, y up, z South,
        so Blender's default import (y up to z up) shows the skeleton in the pipeline's ENU
        coordinates; the rest pose is the anatomical pose facing +z. Samples with a missing
        segment repeat the previous frame (a warning counts them).
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkTable" />
        </DataTypeDomain>
        <Documentation>IMU Skeleton's JointCentres table (landmark_POS and segment_ORNT over the trial).</Documentation>
      </InputProperty>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" panel_visibility="never">
        <Documentation>The *.bvh file to write.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="UnitsPerMetre" command="SetUnitsPerMetre" number_of_elements="1"
                            default_values="100">
        <DoubleRangeDomain name="range" min="0.001" max="1000000" />
        <Documentation>BVH length units per metre: 100 (default) writes centimetres, the usual unit of animation tools; 1 writes metres.</Documentation>
      </DoubleVectorProperty>
      <Hints>
        <WriterFactory extensions="bvh" file_description="Biovision Hierarchy (skeleton motion)" />
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
