#pragma once
// The state update of one track from its association: the kinematic state, the box size and the
// appearance memory, by the association's update kind.
//
//   StateUpdate::kPda   PDA of state and size with beta_ij (pedtrack/filter/pda.hpp, the paper's
//                       eqs. jipda_state_update / jipda_cov_update); the memory takes the soft
//                       beta-weighted update (AppearanceMemory::blend).
//   StateUpdate::kHard  Kalman update (Joseph form) with the best measurement, if any; the memory
//                       takes its embedding (AppearanceMemory::remember).
//   hard_measurement    per track, overrides both: a hard update with the given measurement
//                       (JIPDA's most likely joint event for tracks sharing a cluster).
// In both, the track records the best measurement (Association::best_measurement) as the
// detection that updated it, and its box as the last associated box.

#include <Eigen/Core>

#include "pedtrack/association/association.hpp"
#include "pedtrack/association/measurement_covariance.hpp"
#include "pedtrack/filter/pda.hpp"
#include "pedtrack/filter/track.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/learning/embedding_memory.hpp"

namespace pedtrack {

/// Updates track j of `association` with the frame's measurements. Returns whether a
/// measurement updated it (a hit). `f` is the frame the measurements came from (for the box).
inline bool update_track(Track& track, const Innovation<kStateDim, kMeasurementDim>& kinematic,
                         const Innovation<2, 2>& size, const Measurements& m,
                         const Association& association, Eigen::Index j, const TrackModel& model,
                         const MemoryRules& memory, const FrameView& f) {
  const auto n = m.size();
  const Eigen::Index hard = association.hard_measurement.empty()
                                ? Association::kPdaUpdate
                                : association.hard_measurement[static_cast<std::size_t>(j)];
  const bool pda = association.update == StateUpdate::kPda && hard == Association::kPdaUpdate;
  const Eigen::Index best = hard == Association::kPdaUpdate ? association.best_measurement(j) : hard;
  if (pda) {
    const SparseRowView beta = association.beta.row(j);
    VectorXd dense_beta;  // beta_ij of every measurement, for the updates that read all n
    if (m.has_covariances() || m.has_embeddings()) {
      dense_beta.setZero(n);
      for (int e = 0; e < beta.size; ++e) dense_beta(beta.col[e]) = beta.value[e];
    }
    track.state = m.has_covariances()
                      ? pda_update_per_measurement(track.state, model.h(), m, dense_beta)
                      : pda_update<kStateDim, kMeasurementDim>(track.state, kinematic, m.z, beta);
    track.size = pda_update<2, 2>(track.size, size, m.sizes, beta);
    if (m.has_embeddings()) track.appearance.blend(m.embeddings, dense_beta, memory.momentum);
  } else if (best >= 0) {
    model.update_hard(track, kinematic, size, m, best);
    if (m.has_embeddings()) track.appearance.remember(m.embeddings.row(best), memory);
  }
  track.existence = association.existence(j);
  if (best < 0) return false;
  const auto row = m.rows[static_cast<std::size_t>(best)];
  track.detection = row;
  track.last_box = f.boxes.row(row);
  return true;
}

}  // namespace pedtrack
