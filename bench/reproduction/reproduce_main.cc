// reproduce: regenerates Figs. 1, 2, 4 and 5 of Lee, Zhang & Hogan 2021 as
// CSV + SVG and, for --figure all, docs/REPRODUCTION.md; with --estimators
// also the GMM / ML comparison (estimator_comparison.h), which is the slow
// part and therefore opt-in (the doc is regenerated with it).
//
//   reproduce --figure all|1|2|4|5|estimators --out docs/figures [--quick]
//             [--estimators] [--threads N] [--doc PATH]
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "bench/reproduction/csv_table.h"
#include "bench/reproduction/estimator_report.h"
#include "bench/reproduction/experiments.h"
#include "bench/reproduction/figures.h"
#include "bench/reproduction/report.h"
#include "core/plot/figure.h"

namespace br = balance::reproduction;

namespace {

constexpr const char* kUsage =
    "usage: reproduce --figure all|1|2|4|5|estimators --out DIR [--quick] [--estimators]\n"
    "                 [--threads N] [--doc PATH]\n"
    "  --figure   which figure of Lee, Zhang & Hogan 2021 to reproduce (default all);\n"
    "             estimators: only the GMM / ML comparison, as Markdown on stdout\n"
    "  --estimators  with --figure all: add the GMM / ML comparison to the report\n"
    "  --out      directory for figN.csv and figN.svg (default docs/figures)\n"
    "  --quick    fewer Monte-Carlo iterations (Fig. 1-2 and the scalar comparison: 20,\n"
    "             Figs. 4-5 and their comparison: 3), for a smoke run\n"
    "  --threads  worker threads, 0 = all cores (default 0); results do not depend on it\n"
    "  --doc      markdown report path for --figure all (default DIR/../REPRODUCTION.md)\n";

struct Args {
  std::string figure = "all";
  std::string out = "docs/figures";
  std::string doc;
  bool quick = false;
  bool estimators = false;
  int threads = 0;
};

bool Parse(int argc, char** argv, Args* args, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&](std::string* target) {
      if (i + 1 >= argc) {
        *error = flag + " needs a value";
        return false;
      }
      *target = argv[++i];
      return true;
    };
    std::string threads;
    if (flag == "--figure") {
      if (!value(&args->figure)) return false;
    } else if (flag == "--out") {
      if (!value(&args->out)) return false;
    } else if (flag == "--doc") {
      if (!value(&args->doc)) return false;
    } else if (flag == "--quick") {
      args->quick = true;
    } else if (flag == "--estimators") {
      args->estimators = true;
    } else if (flag == "--threads") {
      if (!value(&threads)) return false;
      char* end = nullptr;
      const long n = std::strtol(threads.c_str(), &end, 10);
      if (end == threads.c_str() || *end != '\0' || n < 0 || n > 256) {
        *error = "--threads must be an integer in [0, 256]";
        return false;
      }
      args->threads = static_cast<int>(n);
    } else if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      *error = "unknown argument " + flag;
      return false;
    }
  }
  if (args->figure != "all" && args->figure != "1" && args->figure != "2" &&
      args->figure != "4" && args->figure != "5" && args->figure != "estimators") {
    *error = "--figure must be all, 1, 2, 4, 5 or estimators";
    return false;
  }
  if (args->figure == "estimators") args->estimators = true;
  return true;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Write(const std::string& dir, const std::string& name, const br::CsvTable& csv,
           const br::Figure& svg) {
  br::WriteTextFile(dir + "/" + name + ".csv", csv.ToString());
  br::WriteTextFile(dir + "/" + name + ".svg", balance::plot::RenderFigure(svg));
  std::cout << "wrote " << dir << "/" << name << ".csv and .svg\n";
}

// The GMM / ML comparison on the figures' seeds and on a second seed set
// (the next seed: IterationSeed hashes it, so the streams are unrelated).
void RunEstimatorComparison(br::ReproductionResults* r) {
  r->estimators = true;
  br::DipGridConfig second4 = r->figure4_config, second5 = r->figure5_config;
  second4.seed = second5.seed = r->figure4_config.seed + 1;
  r->estimators_fig4 = br::CompareEstimators(r->figure4_config);
  r->estimators_fig4_second = br::CompareEstimators(second4);
  r->estimators_fig5 = br::CompareEstimators(r->figure5_config);
  r->estimators_fig5_second = br::CompareEstimators(second5);
  r->scalar_estimators_config = br::ScalarEstimatorConfig(r->figure1_config);
  const auto start = std::chrono::steady_clock::now();
  r->scalar_estimators = br::RunScalarSweep(r->scalar_estimators_config);
  r->seconds_scalar_estimators = SecondsSince(start);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  std::string error;
  if (!Parse(argc, argv, &args, &error)) {
    std::cerr << "reproduce: " << error << "\n" << kUsage;
    return 2;
  }
  const bool all = args.figure == "all";
  br::ReproductionResults r;
  r.quick = args.quick;
  r.threads = args.threads;
  r.figure1_config.threads = r.figure2_config.threads = args.threads;
  r.figure4_config.threads = r.figure5_config.threads = args.threads;
  r.figure5_config.lqr_case = br::LqrCase::kCase2;
  if (args.quick) {
    r.figure1_config.iterations = r.figure2_config.iterations = 20;
    r.figure4_config.iterations = r.figure5_config.iterations = 3;
  }
  try {
    if (all || args.figure == "1") {
      const auto start = std::chrono::steady_clock::now();
      r.figure1 = br::RunScalarSweep(r.figure1_config);
      r.seconds_figure1 = SecondsSince(start);
      Write(args.out, "fig1", br::Figure1Csv(r.figure1), br::Figure1Svg(r.figure1));
    }
    if (all || args.figure == "2") {
      const auto start = std::chrono::steady_clock::now();
      r.figure2 = br::RunHyperparameterSweep(r.figure2_config);
      r.seconds_figure2 = SecondsSince(start);
      Write(args.out, "fig2", br::Figure2Csv(r.figure2), br::Figure2Svg(r.figure2));
    }
    if (all || args.figure == "4") {
      const auto start = std::chrono::steady_clock::now();
      r.figure4 = br::RunDipGrid(r.figure4_config);
      r.seconds_figure4 = SecondsSince(start);
      Write(args.out, "fig4", br::DipCsv(r.figure4),
            br::DipSvg("Fig. 4 reproduction: DIP case 1, mean errors", r.figure4_config,
                       r.figure4));
    }
    if (all || args.figure == "5") {
      const auto start = std::chrono::steady_clock::now();
      r.figure5 = br::RunDipGrid(r.figure5_config);
      r.seconds_figure5 = SecondsSince(start);
      Write(args.out, "fig5", br::DipCsv(r.figure5),
            br::DipSvg("Fig. 5 reproduction: DIP case 2, mean errors", r.figure5_config,
                       r.figure5));
    }
    if (args.estimators) RunEstimatorComparison(&r);
    if (args.figure == "estimators") {
      br::EstimatorSections(r, std::cout);
    }
    if (all) {
      const std::filesystem::path out(args.out);
      std::string doc = args.doc;
      if (doc.empty()) {
        doc = (out.has_parent_path() ? out.parent_path() : std::filesystem::path("."))
                  .append("REPRODUCTION.md")
                  .string();
      }
      const std::string relative =
          std::filesystem::relative(std::filesystem::absolute(out),
                                    std::filesystem::absolute(doc).parent_path())
              .generic_string();
      br::WriteTextFile(doc, br::RenderReproductionMarkdown(r, relative));
      std::cout << "wrote " << doc << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "reproduce: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
