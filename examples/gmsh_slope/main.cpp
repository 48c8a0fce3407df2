// A slope drawn in Gmsh: a `.msh` whose physical groups name a fixed bed, rock blocks, a soil
// region and monitor points, with a materials file, runs as a landslide with no scene code of
// its own (examples/scenes/gmsh_scene.hpp; docs/examples/gmsh_slope.md).
//
//   gmsh_slope [--mesh FILE.msh] [--materials FILE] [--time SECONDS] [--out DIR] [--frames N]
//              [--threads N] [--no-plots] [--seed N] [--particles-per-block N]
//              [--block-penalty K] [--settle SECONDS] [--max-particles N]
//
// Without --mesh it runs slope.msh, which the build meshes from the shipped slope.geo with
// Debian's gmsh. --materials defaults to the mesh's name with the extension .materials. Writes
// ParaView frames (gmsh_slope.pvd), points.csv (the monitors), globals.csv and PNGs into DIR and
// ends with `mass_change=<relative> centre_drop=<m> max_displacement=<m> particles=<n>
// blocks=<n> time=<s>`.

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "bpcm/io/gmsh_reader.hpp"
#include "landslide_cli.hpp"
#include "scenes/gmsh_scene.hpp"

// The mesh the build made from slope.geo (CMakeLists.txt; empty when gmsh was not found).
#ifndef BPCM_GMSH_SLOPE_MESH
#define BPCM_GMSH_SLOPE_MESH ""
#endif

int main(int argc, char** argv) {
  landslide::ranks ranks(argc, argv);
  return ranks.finish(examples::guarded_main([&] {
    namespace fs = std::filesystem;
    const std::string program = "gmsh_slope";
    landslide::options o;
    o.out = fs::path("out") / program;
    o.scale = "gmsh";  // what landslide::run records in a checkpoint; gmsh_slope has no restart
    std::string mesh = BPCM_GMSH_SLOPE_MESH, materials_file;
    double t_end = 3.0, settle = 0.3;
    gmsh_scene::options so;
    examples::command_line c(
        program, program +
                     " [--mesh FILE.msh] [--materials FILE] [--time SECONDS] [--out DIR]"
                     " [--frames N] [--threads N] [--no-plots] [--seed N]"
                     " [--particles-per-block N] [--block-penalty K] [--settle SECONDS]"
                     " [--max-particles N] [--node-substeps N]");
    c.option("--mesh", [&](const std::string& v) { mesh = v; });
    c.option("--materials", [&](const std::string& v) { materials_file = v; });
    c.option("--time", [&](const std::string& v) { t_end = c.positive("--time", v); });
    landslide::add_run_options(c, o);
    c.option("--seed", [&](const std::string& v) {
      so.seed = static_cast<std::uint64_t>(c.integer("--seed", v, 0, 1LL << 53));
    });
    c.option("--particles-per-block", [&](const std::string& v) {
      so.particles_per_block = static_cast<int>(c.integer("--particles-per-block", v, 1, 10000));
    });
    c.option("--block-penalty",
             [&](const std::string& v) { so.block_penalty = c.positive("--block-penalty", v); });
    c.option("--max-particles", [&](const std::string& v) {
      so.max_particles = static_cast<bpcm::index>(c.integer("--max-particles", v, 1, 1LL << 30));
    });
    c.option("--settle", [&](const std::string& v) {
      settle = c.number("--settle", v);
      bpcm::require(settle >= 0.0, program, ": --settle must be >= 0, got ", v);
    });
    c.parse(argc, argv);
    landslide::check_ranks(program);
#if defined(_OPENMP)
    omp_set_num_threads(o.threads);
#endif
    bpcm::require(!mesh.empty(), program,
                  ": no --mesh given, and the build made no slope.msh (gmsh was not found when "
                  "CMake configured; apt-get install gmsh, or mesh slope.geo yourself)");
    if (materials_file.empty()) materials_file = fs::path(mesh).replace_extension(".materials");

    // Everything is read and checked before the packing, the one long step of the set-up.
    const auto wall0 = std::chrono::steady_clock::now();
    const auto g = bpcm::read_gmsh<2>(mesh);
    const gmsh_scene::materials mats = gmsh_scene::read_materials(materials_file);
    gmsh_scene::model<2> m(so.seed);
    const gmsh_scene::scene s = gmsh_scene::build(m, g, mesh, mats, so);
    m.use_stable_time_step();
    const std::chrono::duration<double> built = std::chrono::steady_clock::now() - wall0;
    std::printf(
        "%s: %s: %zu bed bodies, %zu rock bodies (%lld tri3 in all), %lld soil particles (mean "
        "radius %.3g m), %zu bonds, %zu monitors, Verlet skin %.3g m (%.3f s wall)\n",
        program.c_str(), mesh.c_str(), s.bed_bodies.size(), s.rock_bodies.size(),
        static_cast<long long>(m.blocks.elements.size()), static_cast<long long>(s.soil_particles),
        s.mean_radius, s.bonds, s.monitors.size(), m.settings.verlet_skin, built.count());
    for (const auto& p : s.monitors)
      std::printf("%s: monitor %s follows %s %lld\n", program.c_str(), p.label.c_str(),
                  p.particle ? "particle" : "block node", static_cast<long long>(p.node));
    // Gravity is brought on with local damping before the clock starts (a slope placed at rest,
    // not dropped), as in the paper's slopes (docs/examples/rsa_slope.md).
    const auto wall1 = std::chrono::steady_clock::now();
    if (settle > 0.0) landslide::settle(m, settle, 0.8);
    const std::chrono::duration<double> settling = std::chrono::steady_clock::now() - wall1;
    std::printf("%s: time step %.3g s, %zu bonds intact after settling (%.3f s wall)\n",
                program.c_str(), m.time_step(), static_cast<std::size_t>(m.history().size()),
                settling.count());
    const auto [mass0_free, centre0] = gmsh_scene::free_mass_centre(m, s.first_free_node);
    (void)mass0_free;
    const auto [mass0, mass1] =
        landslide::run(m, program, o, t_end, t_end / 200.0, s.monitors, std::nullopt);
    const auto centre1 = gmsh_scene::free_mass_centre(m, s.first_free_node).second;
    // The closing line: mass kept (replacement conserves it, Eq. 23), how far the centre of mass
    // of what moves has come down, and the examples' usual summary.
    std::printf("mass_change=%.3g centre_drop=%.6g ", std::abs(mass1 - mass0) / mass0,
                centre0[1] - centre1[1]);
    landslide::print_last_line(m, s.first_free_node, static_cast<long long>(s.rock_bodies.size()));
    return 0;
  }));
}
