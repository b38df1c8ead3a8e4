// bench_clients_make_cohort N TRIALS SAMPLES DIR: writes a cohort of N
// subjects (DIR/S<k>/trial<j>.csv, synthetic AR(1) trials) and
// DIR/manifest.csv, the input of cohort_throughput.sh.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/clients/synthetic_trial.h"
#include "clients/io/atomic_file.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s SUBJECTS TRIALS SAMPLES DIR\n", argv[0]);
    return 1;
  }
  const int subjects = std::atoi(argv[1]), trials = std::atoi(argv[2]);
  const size_t samples = static_cast<size_t>(std::atol(argv[3]));
  const std::string dir = argv[4];
  std::string manifest = "pseudonym,trials,condition\n";
  for (int s = 1; s <= subjects; ++s) {
    char id[16];
    std::snprintf(id, sizeof(id), "S%04d", s);
    std::filesystem::create_directories(dir + "/" + id);
    manifest += std::string(id) + ",";
    for (int k = 1; k <= trials; ++k) {
      const std::string name = std::string(id) + "/trial" + std::to_string(k) + ".csv";
      balance::clients::WriteFileAtomically(dir + "/" + name,
                                            balance::clients::bench::SyntheticTrialCsv(samples, 7919u * s + k));
      manifest += (k > 1 ? ";" : "") + name;
    }
    manifest += std::string(",") + (s % 2 ? "eyes-open" : "eyes-closed") + "\n";
  }
  balance::clients::WriteFileAtomically(dir + "/manifest.csv", manifest);
  return 0;
}
