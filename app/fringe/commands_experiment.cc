// fringe experiment: reproduces a source's study on the virtual scanner and writes its tables and
// plots (graycode-degradation: graycode_mrf.md §7).
#include <iostream>

#include "app/fringe/cli.h"
#include "core/pipeline/graycode_study.h"

namespace fringe::cli {
using base::Status;
using nlohmann::json;

std::function<int()> SetupExperiment(CLI::App* app) {
  struct Args {
    std::string name, out;
    bool json = false;
    pipeline::GrayStudyOptions study;
    int width = 0, height = 0;
  };
  auto a = std::make_shared<Args>();
  app->add_option("name", a->name, "the study: graycode-degradation")->required();
  app->add_option("--out", a->out, "output folder (created): results.csv, xi.csv and the plots")->required();
  app->add_option("--noise", a->study.noise_sigma, "camera noise sigma after the contrast reduction (8-bit DN)")
      ->check(FiniteIn(0, 50));
  app->add_option("--cameras", a->study.cameras, "cameras on the baseline, camera 0 included")->check(CLI::Range(2, 8));
  app->add_option("--baseline", a->study.baseline_mm, "spacing of the cameras (mm)")->check(FiniteIn(0.1, 100));
  app->add_option("--width", a->width, "crop the 1008x1018 sensor to this width (with --height)")
      ->check(CLI::Range(32, 4096));
  app->add_option("--height", a->height, "crop the sensor to this height (with --width)")->check(CLI::Range(32, 4096));
  app->add_option("--pixel-scale", a->study.pixel_scale,
                  "scale the cameras' focal length and sensor (0.5: two projector pixels per camera pixel)")
      ->check(FiniteIn(0.1, 4));
  app->add_option("--kc", a->study.gray.k_c, "confident bit: |bit - inverse| > KC x contrast")->check(FiniteIn(1e-6, 0.999999));
  app->add_option("--kr", a->study.gray.k_r, "a pixel sees the projector: contrast > KR (8-bit DN)")->check(FiniteIn(0, 254));
  app->add_option("--xi", a->study.gray.xi, "M2's smoothness weight in the K sweep")->check(FiniteIn(0, 1e6));
  app->add_option("--xi-k", a->study.xi_contrast_reduction, "contrast reduction of the xi sweep (percent)")
      ->check(FiniteIn(0, 99));
  app->add_option("--seed", a->study.seed, "noise and ICM seed");
  app->add_flag("--json", a->json, "print the results as JSON");
  return [a]() {
    if (a->name != "graycode-degradation")
      return Fail(Status::InvalidArgument("experiment: unknown '" + a->name + "' (graycode-degradation)"));
    if ((a->width > 0) != (a->height > 0))
      return Fail(Status::InvalidArgument("experiment: give --width and --height together"));
    a->study.width = a->width;
    a->study.height = a->height;
    a->study.gray.seed = a->study.seed;
    base::JobContext job([&](const base::Progress& p) {
      if (!a->json) std::cerr << "\r" << p.stage << " " << static_cast<int>(100 * p.fraction) << "%   " << std::flush;
      return true;
    });
    pipeline::GrayStudy study;
    Status s = pipeline::RunGrayCodeStudy(a->study, &study, &job);
    if (!a->json) std::cerr << "\n";
    if (!s.ok()) return Fail(s);
    s = pipeline::WriteGrayCodeStudy(study, a->out);
    if (!s.ok()) return Fail(s);
    if (a->json) {
      json rows = json::array(), xis = json::array();
      for (const auto& r : study.rows)
        rows.push_back({{"K", r.contrast_reduction}, {"method", r.method}, {"code_error_px", r.code_error_px},
                        {"disparity_error_px", r.disparity_error_px}, {"recovered_pixels", r.recovered_pixels},
                        {"labelled_pixels", r.labelled_pixels}, {"confident_fraction", r.confident_fraction},
                        {"icm_iterations", r.icm_iterations}, {"ms", r.ms}});
      for (const auto& r : study.xi_rows) xis.push_back({{"xi", r.xi}, {"method", r.method}, {"code_error_px", r.code_error_px}});
      PrintJson({{"experiment", a->name}, {"out", a->out}, {"rho", study.rho}, {"results", rows}, {"xi", xis}});
    } else {
      std::printf("%5s %-3s %14s %18s %16s\n", "K", "", "code_error_px", "disparity_error_px", "recovered_pixels");
      for (const auto& r : study.rows)
        std::printf("%5.0f %-3s %14.4f %18.4f %16ld\n", r.contrast_reduction, r.method.c_str(), r.code_error_px,
                    r.disparity_error_px, r.recovered_pixels);
      std::printf("wrote results.csv, xi.csv and the plots to %s\n", a->out.c_str());
    }
    return 0;
  };
}

}  // namespace fringe::cli
