#include "garment_prediction/bench/bullet_cloth.h"

#include <chrono>
#include <memory>

#include <BulletSoftBody/btDefaultSoftBodySolver.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include "garment_prediction/core/physics/cloth_material.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

BulletRun runBulletFlag(const SceneConfig& config, int substeps, int frames) {
  if (config.kind != SceneKind::kFlag) throw InputError("the Bullet peer runs the flag scene only");
  if (substeps < 1 || frames < 1) throw InputError("Bullet flag: substeps and frames must be positive");
  const ClothMaterial material = loadMaterial(config.materials_path, config.material);
  ClothScene ours(config);  // for the wind schedule

  btSoftBodyRigidBodyCollisionConfiguration collision;
  btCollisionDispatcher dispatcher(&collision);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDefaultSoftBodySolver soft_solver;
  btSoftRigidDynamicsWorld world(&dispatcher, &broadphase, &solver, &collision, &soft_solver);
  const Eigen::Vector3d g = config.solver.gravity_m_s2;
  world.setGravity(btVector3(g.x(), g.y(), g.z()));
  btSoftBodyWorldInfo& info = world.getWorldInfo();
  info.m_gravity = btVector3(g.x(), g.y(), g.z());
  info.air_density = static_cast<btScalar>(config.solver.air_density_kg_m3);
  info.m_sparsesdf.Initialize();

  const int nx = config.grid_x, ny = config.grid_y;
  const double y0 = 2.0 - config.height_m;
  // Node (i, j) is i + j * nx, as in makeGrid: i along the width (x, away from the pole), j up the pole (y).
  btSoftBody* cloth = btSoftBodyHelpers::CreatePatch(
      info, btVector3(0, y0, 0), btVector3(config.width_m, y0, 0), btVector3(0, y0 + config.height_m, 0),
      btVector3(config.width_m, y0 + config.height_m, 0), nx, ny, 0, true);
  std::unique_ptr<btSoftBody> owner(cloth);
  btSoftBody::Material* m = cloth->appendMaterial();
  m->m_kLST = 1.0;
  m->m_kAST = 1.0;
  cloth->generateBendingConstraints(2, m);
  cloth->m_cfg.piterations = 1;
  cloth->m_cfg.aeromodel = btSoftBody::eAeroModel::V_TwoSidedLiftDrag;
  cloth->m_cfg.kDG = static_cast<btScalar>(material.drag);
  cloth->m_cfg.kLF = static_cast<btScalar>(material.lift);
  cloth->m_cfg.kDP = static_cast<btScalar>(std::min(1.0, material.damping_per_s * config.solver.frame_dt_s / substeps));
  cloth->setTotalMass(static_cast<btScalar>(material.density_kg_m2 * config.width_m * config.height_m), true);
  for (int j = 0; j < ny; ++j) cloth->setMass(j * nx, 0);
  world.addSoftBody(cloth);

  BulletRun run;
  const double dt = config.solver.frame_dt_s;
  double seconds = 0.0;
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d wind = ours.windAt(f * dt);
    cloth->setWindVelocity(btVector3(wind.x(), wind.y(), wind.z()));
    const auto t0 = std::chrono::steady_clock::now();
    world.stepSimulation(static_cast<btScalar>(dt), substeps, static_cast<btScalar>(dt / substeps));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MatrixX3dR X(nx * ny, 3);
    for (int i = 0; i < nx * ny; ++i) {
      const btVector3& p = cloth->m_nodes[i].m_x;
      X.row(i) << p.x(), p.y(), p.z();
    }
    run.finite = run.finite && X.allFinite();
    run.frames.push_back(X);
  }
  world.removeSoftBody(cloth);
  run.ms_per_frame = 1000.0 * seconds / frames;
  return run;
}

}  // namespace gp
