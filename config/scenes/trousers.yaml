# The shipped trousers garment on the mannequin, driven by CMU motion capture. Frame: SMPL's (y up), metres.
kind: garment
material: denim
fps: 30
# The truth's setting (docs/physics.md, "The garment truth"): VBD, 4 substeps x 10 sweeps, pinched cloth held with
# the body parts until an edge of theirs passes 1.5x (then they slide out), the cloth's contact with itself, and
# after each frame cloth that passed through itself moved back (4 rounds of contour untangling).
# cloth_sim_node runs its own live quality (config/cloth_sim.yaml).
solver: vbd
substeps: 4
stretch_iterations: 10
vbd: {hold_pinched: true, hold_release_stretch: 1.5, self_collision: true, untangle_rounds: 4}
garment: models/trousers.obj
body_model: models/mannequin.h5
motion: /usr/share/assimp/models/BVH/01_01.bvh
joint_map: config/joint_maps/cmu.yaml   # SMPL joint -> BVH joint (config/joint_maps/*.yaml), for a BVH motion
ramp_s: 1.0        # rest pose -> first motion frame, before the motion starts [s]
settle_s: 0.5      # then held still, so the motion starts from cloth at rest [s]
arm_clearance_m: 0.012   # shoulders opened until the arms keep this from the trunk (body/arm_clearance.h) [m]
leg_clearance_m: 0.015   # hips opened until the legs keep this apart: room for both trouser legs' layers [m]
pin_band_m: 0.025   # vertices within this of the garment's top follow the skinned body (waistbands) [m]
