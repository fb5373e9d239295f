// A downstream program: uses the installed (or added) pedtrack through its umbrella header,
// checks one predict against the closed form and runs the README's Tracker example.
// Exit code 0 on success.
#include <cmath>
#include <cstdio>
#include <pedtrack/pedtrack.hpp>

int main() {
  using namespace pedtrack;
  StateGaussian prior;
  prior.mean << 1.0, 2.0, 3.0, 4.0;
  const auto predicted = predict<kStateDim>(prior, cv_transition(0.5), cv_process_noise(1.0, 0.5));
  // x = x + vx dt
  if (std::abs(predicted.mean(state::kX) - 2.0) > 1e-12) return 1;
  if (std::abs(predicted.mean(state::kY) - 5.0) > 1e-12) return 1;

  // The README's example.
  pedtrack::Tracker tracker(pedtrack::TrackerConfig::image_plane());
  pedtrack::RowMatrixXd boxes(2, 4);  // x1, y1, x2, y2 per row
  boxes << 100, 200, 140, 300, 500, 220, 545, 330;
  pedtrack::VectorXd scores = pedtrack::VectorXd::Ones(2);
  const pedtrack::RowMatrixXd none(0, 0);  // no embeddings, no external positions
  pedtrack::FrameResult r = tracker.step(pedtrack::FrameView{boxes, scores, none, none, 0.0});
  if (r.births.size() != 2 || r.ids.size() != 2) return 2;
  std::printf("pedtrack %s consumer ok\n", PEDTRACK_VERSION);
  return 0;
}
