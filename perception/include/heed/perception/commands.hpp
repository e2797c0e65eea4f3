// `heed costmaps build | show`: the perception module's subcommand of the `heed` CLI.
//
//   heed costmaps build [--out DIR] [--force]   precompute the grids into the cache
//   heed costmaps show  [--out DIR] [--grids DIR]  write PNG slices of every costmap
//
// argv[0] is "costmaps". Returns the process exit code (0 ok, 1 failure, 2 usage).
#pragma once

namespace heed::perception {

int costmaps_main(int argc, char** argv);

}  // namespace heed::perception
