# The shipped short_sleeves garment on the mannequin, driven by CMU motion capture. Frame: SMPL's (y up), metres.
kind: garment
material: cotton
fps: 30
substeps: 20
stretch_iterations: 4   # stretch sweeps per substep: fine garments need them (see README)
garment: models/short_sleeves.obj
body_model: models/mannequin.h5
motion: /usr/share/assimp/models/BVH/01_01.bvh
joint_map: config/joint_maps/cmu.yaml   # SMPL joint -> BVH joint (config/joint_maps/*.yaml), for a BVH motion
ramp_s: 1.0        # rest pose -> first motion frame, before the motion starts [s]
pin_band_m: 0.0   # vertices within this of the garment's top follow the skinned body (waistbands) [m]
