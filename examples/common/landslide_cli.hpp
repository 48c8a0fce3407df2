#pragma once
// The command line of the two landslide examples (rsa_slope, bedding_slope), on the examples'
// parser (examples/common/cli.hpp, CLI11). Apart from landslide_common.hpp so that the tests,
// which build the scenes, do not compile the parser.

#include <cstdio>
#include <cstdlib>
#include <string>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "bpcm/io/checkpoint.hpp"
#if defined(BPCM_HAS_MPI)
#include "bpcm/mpi/communicator.hpp"
#endif
#include "cli.hpp"
#include "scenes/landslide_common.hpp"

namespace landslide {

/// A restart continues the scene its checkpoint was written for: its records "scale" and "dim"
/// are read before the scene is built (bpcm::read_checkpoint_extras), taken where the command
/// line leaves them out, and one given with another value is an error, so a paper-scale
/// checkpoint is never described and monitored as the small scene.
inline void adopt_checkpoint_scene(options& o, const std::string& program) {
  const fs::path& file = o.restart.restart;
  const bpcm::checkpoint_extras scene = bpcm::read_checkpoint_extras(file);
  const std::string scale = scene.get_text("scale");
  const int dim = scene.get<int>("dim");
  bpcm::require(!o.scale_given || scale == o.scale, program, ": --restart ", file.string(),
                " continues the scene --scale ", scale, ", not --scale ", o.scale,
                " (leave --scale out, or start a new run)");
  bpcm::require(!o.dim_given || dim == o.dim, program, ": --restart ", file.string(),
                " continues the scene --dim ", dim, ", not --dim ", o.dim,
                " (leave --dim out, or start a new run)");
  o.scale = scale;
  o.dim = dim;
}

/// Declares on `c` the options of a landslide run that every landslide example shares:
/// `[--out DIR] [--frames N] [--threads N] [--no-plots] [--node-substeps N]`.
inline void add_run_options(examples::command_line& c, options& o) {
  c.option("--out", [&](const std::string& v) { o.out = v; });
  c.option("--frames", [&](const std::string& v) {
    o.frames = static_cast<int>(c.integer("--frames", v, 1, 100000));
  });
  c.option("--threads", [&](const std::string& v) {
    o.threads = static_cast<int>(c.integer("--threads", v, 1, 1024));
  });
  c.flag("--no-plots", [&] { o.plots = false; });
  c.option("--node-substeps", [&](const std::string& v) {
    o.node_substeps = static_cast<int>(c.integer("--node-substeps", v, 0, bpcm::max_node_substeps));
    o.node_substeps_given = true;
  });
}

/// The MPI ranks of a landslide run, for the life of main(). Built with bpcm::mpi, MPI is
/// started; under mpirun on several ranks every rank builds, restores and settles the same
/// scene, landslide::run steps it decomposed (mpi::distributed_model), and the standard output
/// of every rank but 0 is closed, so that rank 0 prints for the run (errors still reach the
/// standard error of the rank that has them).
class ranks {
 public:
  ranks(int& argc, char**& argv)
#if defined(BPCM_HAS_MPI)
      : mpi_(argc, argv) {
    if (bpcm::mpi::communicator{}.rank() != 0 && std::freopen("/dev/null", "w", stdout) == nullptr)
      std::fclose(stdout);
  }
#else
  {
    (void)argc, (void)argv;
  }
#endif
  /// The program's exit status `rc`; an error on some ranks only stops them all, which would
  /// otherwise wait for it in a collective call.
  int finish(int rc) {
#if defined(BPCM_HAS_MPI)
    std::fflush(stdout);
    if (rc != 0 && bpcm::mpi::communicator{}.size() > 1) MPI_Abort(MPI_COMM_WORLD, rc);
#endif
    return rc;
  }

 private:
#if defined(BPCM_HAS_MPI)
  bpcm::mpi::environment mpi_;
#endif
};

/// Built without bpcm::mpi, a landslide example runs on one rank, with threads (--threads):
/// started by mpirun on several ranks, each rank would run the whole scene and write the same
/// files, so it is refused before anything is built. Built with it, several ranks make one
/// decomposed run (class ranks) and there is nothing to check.
inline void check_ranks([[maybe_unused]] const std::string& program) {
#if !defined(BPCM_HAS_MPI)
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* size = std::getenv(name);
    bpcm::require(size == nullptr || std::atol(size) <= 1, program, ": started as one of ", size,
                  " MPI ranks (", name,
                  "); built without MPI it runs on one rank, with --threads N: under mpirun "
                  "every rank would run the whole scene and write the same files (docs/mpi.md)");
  }
#endif
}

/// Parses `[--scale small|paper] [--time S] [--out DIR] [--frames N] [--threads N]
/// [--no-plots] [--node-substeps N] [--checkpoint-every S] [--restart FILE]`, if `with_dim`
/// `[--dim 2|3]`, and if `with_clusters` `[--min-radius-ratio R]`; with --restart the scene
/// options come from the checkpoint (adopt_checkpoint_scene).
inline options parse(const std::string& program, int argc, char** argv, bool with_dim,
                     bool with_clusters = false) {
  options o;
  o.out = fs::path("out") / program;
  examples::command_line c(program, program +
                                        " [--scale small|paper] [--time SECONDS] [--out DIR]"
                                        " [--frames N] [--threads N] [--no-plots]" +
                                        (with_dim ? " [--dim 2|3]" : "") +
                                        (with_clusters ? " [--min-radius-ratio R]" : "") +
                                        " [--node-substeps N]");
  c.option("--scale", [&](const std::string& v) {
    o.scale = c.choice("--scale", v, {"small", "paper"});
    o.scale_given = true;
  });
  c.option("--time", [&](const std::string& v) { o.time = c.positive("--time", v); });
  add_run_options(c, o);
  if (with_dim)
    c.option("--dim", [&](const std::string& v) {
      o.dim = static_cast<int>(c.integer("--dim", v, 2, 3));
      o.dim_given = true;
    });
  if (with_clusters)
    c.option("--min-radius-ratio", [&](const std::string& v) {
      o.min_radius_ratio = c.number("--min-radius-ratio", v);
      bpcm::require(o.min_radius_ratio >= 0.0 && o.min_radius_ratio < 1.0, program,
                    ": --min-radius-ratio must lie in [0, 1), got ", v);
      o.min_radius_ratio_given = true;
    });
  o.restart.add_to(c);
  c.parse(argc, argv);
  check_ranks(program);
  if (o.restart.restarting()) adopt_checkpoint_scene(o, program);
#if defined(_OPENMP)
  omp_set_num_threads(o.threads);
#endif
  return o;
}

}  // namespace landslide
