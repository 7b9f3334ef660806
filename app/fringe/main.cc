// fringe: the Fringe Studio command line (simulate, scan, decode, reconstruct, mesh, evaluate, bench).
#include <exception>
#include <iostream>

#include "app/fringe/cli.h"
#include "core/base/memory.h"

int main(int argc, char** argv) {
  fringe::base::TuneAllocatorForLargeImages();
  try {
    return fringe::cli::RunCli(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "fringe: internal error: " << e.what() << "\n";
    return 3;
  }
}
