// The bedding rock slope (seed paper §4.4, Figs. 12–13): a strain-softening slide body on a
// rigid bedding plane breaks progressively into particles. See docs/examples/bedding_slope.md.
//
//   bedding_slope [--scale small|paper] [--time SECONDS] [--out DIR] [--frames N] [--threads N]
//                 [--dim 2|3] [--min-radius-ratio R] [--no-plots] [--checkpoint-every SECONDS]
//                 [--restart FILE]
//
// Writes ParaView frames (bedding_slope.pvd), points.csv (P1–P3), globals.csv and PNGs into DIR
// and ends with `max_displacement=<m> particles=<n> blocks=<n> time=<s>` (blocks: live elements
// of the slide body). --checkpoint-every writes DIR/bedding_slope_checkpoint_<step>.bpcm;
// --restart FILE continues one to --time (the absolute end time, same --dim and --scale) with the
// same closing line as a run that never stopped.

#include <cstdio>
#include <exception>

#include "landslide_cli.hpp"
#include "scenes/bedding_scene.hpp"

namespace {

template <int D>
void run(const landslide::options& o) {
  const bool paper = o.scale == "paper";
  const bedding::geometry g =
      D == 3 ? bedding::small_3d() : (paper ? bedding::paper() : bedding::small());
  // The paper's slide lasts tens of seconds; the small cases run a shortened 8 s (2D) and 3 s
  // (3D: the intact slide, then the first blocks break; docs/examples/bedding_slope.md).
  const double t_end = o.time.value_or(paper ? 60.0 : (D == 3 ? 3.0 : 8.0));
  bedding::model<D> m(g.seed);
  const bedding::scene s = bedding::build<D>(m, g);
  m.generation_params.min_radius_ratio = o.min_radius_ratio;
  const auto& scene_body = m.blocks.bodies[s.body];
  std::printf(
      "bedding_slope: %dD, slide body of %lld elements, %d particles per failed block "
      "(radii >= %g of the inscribed radius), E = %g Pa, c = T = %g Pa\n",
      D, static_cast<long long>(scene_body.element_count), g.particles_per_block,
      o.min_radius_ratio, g.young, g.cohesion);
  m.use_stable_time_step();
  // --restart: the scene built above is replaced by the checkpoint's state (settled already),
  // its generation parameters included.
  const auto resumed = examples::restore(m, o.restart, "bedding_slope", t_end);
  bpcm::require(!resumed || !o.min_radius_ratio_given ||
                    m.generation_params.min_radius_ratio == o.min_radius_ratio,
                "bedding_slope: --restart ", o.restart.restart.string(),
                " continues --min-radius-ratio ", m.generation_params.min_radius_ratio, ", not ",
                o.min_radius_ratio, " (leave it out, or start a new run)");
  // The body is placed at rest on the plane: gravity is brought on with local damping first.
  if (!resumed) landslide::settle(m, 0.2, 0.8);
  std::printf("bedding_slope: time step %.3g s\n", m.time_step());
  landslide::run(m, "bedding_slope", o, t_end, t_end / 200.0, s.monitors, resumed);
  // A restart replaced the model's bodies: read the body again (a reference from before it
  // would dangle).
  const auto& body = m.blocks.bodies[s.body];
  long long live = 0;
  for (auto e = body.first_element; e < body.first_element + body.element_count; ++e)
    live += m.blocks.elements.alive[e] ? 1 : 0;
  landslide::print_last_line(m, s.first_free_node, live);
}

}  // namespace

int main(int argc, char** argv) {
  landslide::ranks ranks(argc, argv);
  return ranks.finish(examples::guarded_main([&] {
    const landslide::options o = landslide::parse("bedding_slope", argc, argv, true, true);
    if (o.dim == 3) {
      bpcm::require(o.scale == "small", "bedding_slope: --dim 3 has only the small scale, got '",
                    o.scale, "'");
      run<3>(o);
    } else {
      run<2>(o);
    }
    return 0;
  }));
}
