#pragma once
// Cloth materials in SI units and their YAML presets (config/materials.yaml).

#include <string>

namespace gp {

/// A cloth material. Compliances are XPBD's (inverse stiffness).
struct ClothMaterial {
  std::string name = "cotton";
  double density_kg_m2 = 0.15;        ///< areal density [kg/m^2], > 0
  double stretch_compliance = 1e-7;   ///< edge stretch compliance [m/N]: 0 = inextensible
  double bend_stiffness_nm = 2e-6;    ///< isometric bending stiffness [N m], >= 0
  double damping_per_s = 0.3;         ///< velocity damping [1/s], >= 0
  double friction = 0.4;              ///< Coulomb friction against colliders, >= 0
  double thickness_m = 0.004;         ///< collision margin kept from colliders [m], > 0
  double drag = 1.0;                  ///< aerodynamic drag coefficient (normal) [unitless], >= 0
  double lift = 0.3;                  ///< aerodynamic lift coefficient [unitless], >= 0
};

/// Throws InputError naming the first field out of range.
void validateMaterial(const ClothMaterial& material);

/// Reads preset `name` from a YAML file of presets ({cotton: {density_kg_m2: ...}, ...}); missing fields keep
/// the defaults above. Throws FileError naming the file and the preset or field.
ClothMaterial loadMaterial(const std::string& presets_path, const std::string& name);

}  // namespace gp
