#include <usbl/design/study_report.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace usbl::design {
namespace {

// Numbers in CSV: full precision, NaN as empty.
std::string csv_number(double value) {
  if (!std::isfinite(value)) return "";
  std::ostringstream out;
  out << std::setprecision(10) << value;
  return out.str();
}

void summary_csv_to(std::ostream& out, const DesignSpec& spec, const StudyResult& r) {
  out << "array,reply,elements,max_baseline_m,centre_frequency_hz,wavelength_m,baseline_over_wavelength,"
         "rms_bandwidth_hz,target_horizontal_m,target_depth_m,target_azimuth_deg,design_snr_db,"
         "bearing_std_noise_deg,bearing_std_budget_deg,bearing_std_crb_deg,horizontal_std_m,vertical_std_m,"
         "horizontal_std_noise_m,vertical_std_noise_m,horizontal_std_crb_m,vertical_std_crb_m,eq31_horizontal_m,"
         "p_wrong_cycle,p_reported_wrong,p_unresolved,eligible,recommended\n";
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const auto& c = r.candidates[i];
    for (std::size_t t = 0; t < spec.targets.size(); ++t) {
      const auto& p = c.at_design_snr[t];
      const auto& tg = spec.targets[t];
      out << c.array_name << ',' << c.reply_name << ',' << c.element_count << ',' << csv_number(c.max_baseline_m) << ','
          << csv_number(c.centre_frequency_hz) << ',' << csv_number(c.wavelength_m) << ','
          << csv_number(c.baseline_over_wavelength) << ',' << csv_number(c.rms_bandwidth_hz) << ','
          << csv_number(tg.horizontal_m) << ',' << csv_number(tg.depth_m) << ',' << csv_number(tg.azimuth_deg) << ','
          << csv_number(p.snr_db) << ',' << csv_number(p.bearing_std_noise_deg) << ','
          << csv_number(p.bearing_std_budget_deg) << ',' << csv_number(p.bearing_std_crb_deg) << ','
          << csv_number(p.horizontal_std_m) << ',' << csv_number(p.vertical_std_m) << ','
          << csv_number(p.horizontal_std_noise_m) << ',' << csv_number(p.vertical_std_noise_m) << ','
          << csv_number(p.horizontal_std_crb_m) << ',' << csv_number(p.vertical_std_crb_m) << ','
          << csv_number(p.eq31_horizontal_m) << ',' << csv_number(p.cycle.wrong_best) << ','
          << csv_number(p.cycle.wrong) << ',' << csv_number(p.cycle.unresolved) << ',' << (c.eligible ? 1 : 0) << ','
          << (r.recommended && *r.recommended == i ? 1 : 0) << '\n';
    }
  }
}

void analytic_csv_to(std::ostream& out, const DesignSpec& spec, const StudyResult& r) {
  out << "array,reply,target,snr_db,sigma_cos_x_noise,sigma_cos_y_noise,bearing_std_noise_deg,bearing_std_budget_deg,"
         "bearing_std_crb_deg,range_std_m,horizontal_std_m,vertical_std_m,horizontal_std_noise_m,vertical_std_noise_m,"
         "horizontal_std_crb_m,vertical_std_crb_m,eq31_relative_x,eq31_relative_y,eq31_horizontal_m,"
         "envelope_timing_std_s,p_wrong_cycle,p_reported_wrong,p_unresolved\n";
  for (const auto& c : r.candidates) {
    for (std::size_t t = 0; t < spec.targets.size(); ++t) {
      for (const auto& p : c.analytic[t]) {
        out << c.array_name << ',' << c.reply_name << ',' << t << ',' << csv_number(p.snr_db) << ','
            << csv_number(p.sigma_cos_x_noise) << ',' << csv_number(p.sigma_cos_y_noise) << ','
            << csv_number(p.bearing_std_noise_deg) << ',' << csv_number(p.bearing_std_budget_deg) << ','
            << csv_number(p.bearing_std_crb_deg) << ',' << csv_number(p.range_std_m) << ','
            << csv_number(p.horizontal_std_m) << ',' << csv_number(p.vertical_std_m) << ','
            << csv_number(p.horizontal_std_noise_m) << ',' << csv_number(p.vertical_std_noise_m) << ','
            << csv_number(p.horizontal_std_crb_m) << ',' << csv_number(p.vertical_std_crb_m) << ','
            << csv_number(p.eq31_relative_x) << ',' << csv_number(p.eq31_relative_y) << ','
            << csv_number(p.eq31_horizontal_m) << ',' << csv_number(p.envelope_timing_std_s) << ','
            << csv_number(p.cycle.wrong_best) << ',' << csv_number(p.cycle.wrong) << ','
            << csv_number(p.cycle.unresolved) << '\n';
      }
    }
  }
}

void monte_carlo_csv_to(std::ostream& out, const DesignSpec& spec, const StudyResult& r) {
  out << "array,reply,snr_db,measured_snr_db,trials,resolved,wrong_cycle,ambiguous,lost,correct,"
         "bearing_rms_deg,bearing_rms_se_deg,bearing_std_noise_deg,bearing_std_budget_deg,sigma_cos_x,sigma_cos_y,"
         "range_rms_m,"
         "envelope_timing_factor,p_unresolved_mc,p_unresolved,p_reported_wrong_mc,p_reported_wrong,"
         "wrong_best_mc,p_wrong_cycle_mc,p_wrong_cycle_mc_se,p_wrong_cycle";
  // Per target t: the Monte Carlo cosine and range errors mapped to the target, and the model.
  for (std::size_t t = 0; t < spec.targets.size(); ++t) {
    const std::string n = std::to_string(t);
    out << ",horizontal_rms_target" << n << "_m,horizontal_std_model_target" << n << "_m,vertical_rms_target" << n
        << "_m,vertical_std_model_target" << n << "_m";
  }
  out << "\n";
  for (const auto& c : r.candidates) {
    for (std::size_t k = 0; k < c.monte_carlo.size(); ++k) {
      const auto& m = c.monte_carlo[k];
      const auto& b = c.monte_carlo_best[k];
      const auto& a = c.analytic_at_mc_snr[k];
      out << c.array_name << ',' << c.reply_name << ',' << csv_number(m.snr_db) << ',' << csv_number(m.measured_snr_db)
          << ',' << m.trials << ',' << m.resolved << ',' << m.wrong_cycle << ',' << m.ambiguous << ',' << m.lost << ','
          << m.correct << ',' << csv_number(m.bearing_rms_deg) << ',' << csv_number(m.bearing_rms_se_deg) << ','
          << csv_number(a.bearing_std_noise_deg) << ',' << csv_number(a.bearing_std_budget_deg) << ','
          << csv_number(m.sigma_cos_x) << ',' << csv_number(m.sigma_cos_y) << ',' << csv_number(m.range_rms_m) << ','
          << csv_number(m.envelope_timing_factor) << ',' << csv_number(m.unresolved_probability()) << ','
          << csv_number(a.cycle.unresolved) << ',' << csv_number(m.wrong_cycle_probability()) << ','
          << csv_number(a.cycle.wrong) << ',' << b.wrong_cycle << ',' << csv_number(b.wrong_cycle_probability()) << ','
          << csv_number(b.wrong_cycle_se()) << ',' << csv_number(a.cycle.wrong_best);
      for (std::size_t t = 0; t < spec.targets.size(); ++t) {
        const auto& mt = c.monte_carlo_at_target[t][k];
        const auto& at = c.analytic_at_mc_snr_by_target[t][k];
        // The model beside the Monte Carlo: receiver noise only, or the whole budget when the
        // Monte Carlo draws the error sources too.
        const bool budget = spec.monte_carlo.with_error_sources;
        out << ',' << csv_number(mt.horizontal_rms_m) << ','
            << csv_number(budget ? at.horizontal_std_m : at.horizontal_std_noise_m) << ','
            << csv_number(mt.vertical_rms_m) << ',' << csv_number(budget ? at.vertical_std_m : at.vertical_std_noise_m);
      }
      out << '\n';
    }
  }
}

void table_to(std::ostream& out, const DesignSpec& spec, const StudyResult& r) {
  const auto& tg = spec.targets.front();
  out << "Array design study " << spec.source << ": " << r.candidates.size() << " candidates, design SNR "
      << spec.recommendation.design_snr_db << " dB (post-matched-filter, per element), first target " << tg.horizontal_m
      << " m horizontal, " << tg.depth_m << " m deep, azimuth " << tg.azimuth_deg << " deg\n";
  out << "front end: coarse_sigma_factor " << spec.front_end.coarse_sigma_factor << ", decision margin "
      << spec.front_end.decision_margin << ", envelope timing factor (model) " << spec.front_end.envelope_timing_factor
      << "\n";
  out << "bearing: rms angle error (noise = receiver noise with the front end's estimator, budget = + Eq. 31 "
         "error sources, crb = Cramer-Rao bound); P_wrong = best cycle candidate wrong; P_lost = front end "
         "reports ambiguous or wrong\n\n";
  out << std::left << std::setw(16) << "array" << std::setw(18) << "reply" << std::right << std::setw(7) << "d/lam"
      << std::setw(10) << "noise_deg" << std::setw(11) << "budget_deg" << std::setw(9) << "crb_deg" << std::setw(10)
      << "horiz_m" << std::setw(10) << "vert_m" << std::setw(11) << "P_wrong" << std::setw(11) << "P_lost"
      << "  \n";
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const auto& c = r.candidates[i];
    const auto& p = c.at_design_snr.front();
    out << std::left << std::setw(16) << c.array_name << std::setw(18) << c.reply_name << std::right << std::fixed
        << std::setprecision(2) << std::setw(7) << c.baseline_over_wavelength << std::setprecision(4) << std::setw(10)
        << p.bearing_std_noise_deg << std::setw(11) << p.bearing_std_budget_deg << std::setw(9) << p.bearing_std_crb_deg
        << std::setprecision(3) << std::setw(10) << p.horizontal_std_m << std::setw(10) << p.vertical_std_m
        << std::scientific << std::setprecision(2) << std::setw(11) << p.cycle.wrong_best << std::setw(11)
        << p.cycle.unresolved << std::defaultfloat << (c.eligible ? "  ok" : "")
        << (c.monte_carlo_contradicts ? "  MC: more wrong cycles" : "")
        << (r.recommended && *r.recommended == i ? " <= recommended" : "") << "\n";
  }
  if (spec.monte_carlo.enabled) {
    out << "\nMonte Carlo through the real chain (ScenarioSimulator -> PingProcessor), " << spec.monte_carlo.trials
        << " pings per point, first target's direction, "
        << (spec.monte_carlo.with_error_sources
                ? "error sources drawn " + std::to_string(spec.monte_carlo.realisations) + " times (model: budget)"
                : std::string("receiver noise only (model: noise)"))
        << ":\n";
    out << std::left << std::setw(16) << "array" << std::setw(18) << "reply" << std::right << std::setw(7) << "SNR"
        << std::setw(20) << "bearing_mc_deg" << std::setw(11) << "model_deg" << std::setw(18) << "P_wrong_mc"
        << std::setw(11) << "P_wrong" << std::setw(10) << "P_lost_mc" << std::setw(10) << "P_lost" << std::setw(7)
        << "t/crb"
        << "\n";
    for (const auto& c : r.candidates) {
      for (std::size_t k = 0; k < c.monte_carlo.size(); ++k) {
        const auto& m = c.monte_carlo[k];
        const auto& b = c.monte_carlo_best[k];
        const auto& a = c.analytic_at_mc_snr[k];
        std::ostringstream bearing, wrong;
        bearing << std::fixed << std::setprecision(4) << m.bearing_rms_deg << "+-" << m.bearing_rms_se_deg;
        wrong << std::fixed << std::setprecision(3) << b.wrong_cycle_probability() << "+-" << b.wrong_cycle_se();
        out << std::left << std::setw(16) << c.array_name << std::setw(18) << c.reply_name << std::right << std::setw(7)
            << m.snr_db << std::setw(20) << (m.correct > 0 ? bearing.str() : "-") << std::fixed << std::setprecision(4)
            << std::setw(11)
            << (spec.monte_carlo.with_error_sources ? a.bearing_std_budget_deg : a.bearing_std_noise_deg)
            << std::setw(18) << wrong.str() << std::scientific << std::setprecision(2) << std::setw(11)
            << a.cycle.wrong_best << std::fixed << std::setprecision(3) << std::setw(10) << m.unresolved_probability()
            << std::setw(10) << a.cycle.unresolved << std::setprecision(2) << std::setw(7) << m.envelope_timing_factor
            << std::defaultfloat << "\n";
      }
    }
  }
  out << "\nRecommended: " << r.reason << "\n";
}

}  // namespace

std::string summary_csv(const DesignSpec& spec, const StudyResult& result) {
  std::ostringstream out;
  summary_csv_to(out, spec, result);
  return out.str();
}

std::string analytic_csv(const DesignSpec& spec, const StudyResult& result) {
  std::ostringstream out;
  analytic_csv_to(out, spec, result);
  return out.str();
}

std::string monte_carlo_csv(const DesignSpec& spec, const StudyResult& result) {
  std::ostringstream out;
  monte_carlo_csv_to(out, spec, result);
  return out.str();
}

std::string summary_table(const DesignSpec& spec, const StudyResult& result) {
  std::ostringstream out;
  table_to(out, spec, result);
  return out.str();
}

namespace {

// Plot titles go through gnuplot's enhanced text, where '_' means subscript.
std::string plot_label(std::string text) {
  for (char& ch : text) ch = ch == '_' ? ' ' : ch;
  return text;
}

// File-name part from a candidate name: letters, digits, '.', '-' and '_' only.
std::string file_part(const std::string& text) {
  std::string out;
  for (const char ch : text) out += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-') ? ch : '_';
  return out;
}

// One set of plots per array: every reply band as a line (analytic) and as points joined by
// a line (Monte Carlo through the real chain).
}  // namespace

std::vector<StudyFigure> study_figures(const DesignSpec& spec, const StudyResult& r) {
  const bool budget = spec.monte_carlo.enabled && spec.monte_carlo.with_error_sources;
  const double floor_p = 1e-6;  // log axes: smaller probabilities are left off the plot
  std::vector<std::string> arrays;
  for (const auto& c : r.candidates) {
    if (std::find(arrays.begin(), arrays.end(), c.array_name) == arrays.end()) arrays.push_back(c.array_name);
  }
  std::vector<StudyFigure> figures;
  for (const auto& array_name : arrays) {
    const std::string label = plot_label(array_name);
    io::PlotSpec bearing{"Bearing error vs SNR, " + label + (budget ? " (budget" : " (receiver noise") +
                             "; first target; MC: Monte Carlo through the real chain)",
                         "post-matched-filter SNR per element (dB)",
                         "rms bearing error (deg)",
                         {},
                         false,
                         false,
                         true};
    io::PlotSpec wrong{"Wrong-cycle probability vs SNR, " + label + " (best cycle candidate wrong; MC at margin 0)",
                       "post-matched-filter SNR per element (dB)",
                       "P(wrong cycle)",
                       {},
                       false,
                       false,
                       true};
    io::PlotSpec lost{"Fixes lost (ambiguous) or wrong vs SNR, " + label + " (front end's decision margin)",
                      "post-matched-filter SNR per element (dB)",
                      "P(ambiguous or wrong)",
                      {},
                      false,
                      false,
                      true};
    int colour = 0;  // one hue per reply band: analytic solid, Monte Carlo dashed with points
    for (const auto& c : r.candidates) {
      if (c.array_name != array_name) continue;
      const std::string name = plot_label(c.reply_name);
      const int hue = colour++;
      io::PlotSeries b{name, {}, {}, io::SeriesStyle::line, hue}, w = b, l = b;
      for (const auto& p : c.analytic.front()) {
        b.x.push_back(p.snr_db);
        b.y.push_back(budget ? p.bearing_std_budget_deg : p.bearing_std_noise_deg);
        if (p.cycle.wrong_best >= floor_p) {
          w.x.push_back(p.snr_db);
          w.y.push_back(p.cycle.wrong_best);
        }
        if (p.cycle.unresolved >= floor_p) {
          l.x.push_back(p.snr_db);
          l.y.push_back(p.cycle.unresolved);
        }
      }
      bearing.series.push_back(b);
      wrong.series.push_back(w);
      lost.series.push_back(l);
      if (c.monte_carlo.empty()) continue;
      io::PlotSeries bm{name + " (MC)", {}, {}, io::SeriesStyle::dashed_points, hue}, wm = bm, lm = bm;
      for (std::size_t k = 0; k < c.monte_carlo.size(); ++k) {
        const auto& m = c.monte_carlo[k];
        if (m.correct >= 10) {  // fewer correct fixes give no usable rms
          bm.x.push_back(m.snr_db);
          bm.y.push_back(m.bearing_rms_deg);
        }
        if (c.monte_carlo_best[k].wrong_cycle > 0) {
          wm.x.push_back(m.snr_db);
          wm.y.push_back(c.monte_carlo_best[k].wrong_cycle_probability());
        }
        if (m.unresolved_probability() > 0.0) {
          lm.x.push_back(m.snr_db);
          lm.y.push_back(m.unresolved_probability());
        }
      }
      bearing.series.push_back(bm);
      wrong.series.push_back(wm);
      lost.series.push_back(lm);
    }
    const std::string part = file_part(array_name);
    for (auto [plot, name] :
         {std::pair{bearing, "bearing_vs_snr_" + part + ".png"},
          std::pair{wrong, "wrong_cycle_vs_snr_" + part + ".png"}, std::pair{lost, "lost_vs_snr_" + part + ".png"}}) {
      std::erase_if(plot.series, [](const io::PlotSeries& series) { return series.x.empty(); });
      StudyFigure figure{name, plot, std::nullopt};
      if (plot.series.empty()) {
        std::ostringstream why;
        why << "every value is below " << floor_p;
        figure.not_drawn_reason = why.str();
      }
      figures.push_back(std::move(figure));
    }
  }
  return figures;
}

}  // namespace usbl::design
