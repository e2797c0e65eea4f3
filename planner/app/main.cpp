// heed-planner: the planner process. `heed-planner trajectory ...` runs the
// soft-motion generator on its own (as `heed trajectory`).
#include <cstring>
#include <iostream>

#include "heed/planner/commands.hpp"

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "trajectory") == 0)
    return heed::planner::trajectory_main(argc - 1, argv + 1);
  std::cerr << "usage: heed-planner trajectory ...   (the planner node: not yet)\n";
  return 2;
}
