// The rock–soil aggregate slope (seed paper §4.3, Figs. 9–11): rock blocks embedded in bonded
// soil particles slide down a fixed bed. See docs/examples/rsa_slope.md.
//
//   rsa_slope [--scale small|paper] [--time SECONDS] [--out DIR] [--frames N] [--threads N]
//             [--no-plots] [--checkpoint-every SECONDS] [--restart FILE]
//
// Writes ParaView frames (rsa_slope.pvd), points.csv (P1–P3), globals.csv and PNGs into DIR and
// ends with `max_displacement=<m> particles=<n> blocks=<n> time=<s>`. --checkpoint-every writes
// DIR/rsa_slope_checkpoint_<step>.bpcm; --restart FILE continues one to --time (the absolute
// end time) with the same closing line as a run that never stopped.

#include <chrono>
#include <cstdio>
#include <exception>

#include "landslide_cli.hpp"
#include "scenes/rsa_scene.hpp"

int main(int argc, char** argv) {
  landslide::ranks ranks(argc, argv);
  return ranks.finish(examples::guarded_main([&] {
    const landslide::options o = landslide::parse("rsa_slope", argc, argv, false);
    const bool paper = o.scale == "paper";
    rsa::geometry g = paper ? rsa::paper() : rsa::small();
    // --restart: the checkpoint brings the soil (and replaces the rest), so it is not packed.
    g.soil = !o.restart.restarting();
    // The paper runs 600 s; the small case a shortened 6 s (the start of the slide).
    const double t_end = o.time.value_or(paper ? 600.0 : 6.0);
    rsa::model m(g.seed);
    const rsa::scene s = rsa::build(m, g);
    m.use_stable_time_step();
    // --restart: the scene built above is replaced by the checkpoint's state (settled already).
    const auto resumed = examples::restore(m, o.restart, "rsa_slope", t_end);
    double mean_radius = 0.0;
    for (double r : m.particles.r) mean_radius += r / static_cast<double>(m.particles.size());
    std::printf(
        "rsa_slope: H = %g m, %lld particles (mean radius %.3g m), %zu blocks, %lld tri3, "
        "%zu bonds, Verlet skin %.3g m\n",
        g.height, static_cast<long long>(m.particles.size()), mean_radius, s.rock_bodies.size(),
        static_cast<long long>(m.blocks.elements.size()) -
            static_cast<long long>(m.blocks.bodies[0].element_count +
                                   m.blocks.bodies[1].element_count +
                                   m.blocks.bodies[2].element_count),
        resumed ? static_cast<std::size_t>(m.history().size()) : s.bonds, m.settings.verlet_skin);
    // Gravity is brought on with local damping before the clock starts (a layer placed at
    // rest, not dropped): 0.3 s of damped steps.
    const auto wall0 = std::chrono::steady_clock::now();
    if (!resumed) landslide::settle(m, 0.3, 0.8);
    const std::chrono::duration<double> settling = std::chrono::steady_clock::now() - wall0;
    std::printf("rsa_slope: time step %.3g s, %zu bonds intact%s (%.3f s wall)\n", m.time_step(),
                static_cast<std::size_t>(m.history().size()), resumed ? "" : " after settling",
                settling.count());
    landslide::run(m, "rsa_slope", o, t_end, t_end / 200.0, s.monitors, resumed);
    landslide::print_last_line(m, s.first_free_node, static_cast<long long>(s.rock_bodies.size()));
    return 0;
  }));
}
