# Cloth material presets (SI units). Fields (all optional; defaults in core/physics/cloth_material.h):
#   density_kg_m2       areal density [kg/m^2], > 0
#   stretch_compliance  XPBD edge compliance [m/N] (inverse membrane stiffness), >= 0
#   bend_stiffness_nm   isometric bending stiffness [N m], >= 0
#   damping_per_s       velocity damping [1/s], >= 0
#   friction            Coulomb friction coefficient against colliders, >= 0
#   thickness_m         collision margin [m], > 0
#   drag, lift          aerodynamic coefficients [unitless], >= 0
cotton:
  density_kg_m2: 0.15
  stretch_compliance: 2.0e-4
  bend_stiffness_nm: 2.0e-6
  damping_per_s: 0.3
  friction: 0.4
  thickness_m: 0.004
  drag: 1.0
  lift: 0.3
silk:
  density_kg_m2: 0.06
  stretch_compliance: 1.0e-3
  bend_stiffness_nm: 1.0e-7
  damping_per_s: 0.2
  friction: 0.2
  thickness_m: 0.003
  drag: 1.2
  lift: 0.4
denim:
  density_kg_m2: 0.40
  stretch_compliance: 5.0e-5
  bend_stiffness_nm: 3.0e-5
  damping_per_s: 0.4
  friction: 0.6
  thickness_m: 0.005
  drag: 0.9
  lift: 0.2
