#include "runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>
#include <vector>

#include "closed_loop.h"
#include "railtwin/io/run_csv.h"
#include "railtwin/io/safe_output.h"
#include "railtwin/vehicle/quasi_static.h"
#include "railtwin/vehicle/sensors.h"
#include "railtwin/vehicle/simulator.h"

namespace railtwin::sim {
namespace {

namespace rv = railtwin::vehicle;
using SI = rv::StateIndex;
using Clock = std::chrono::steady_clock;

std::string Join(const std::string& dir, const std::string& file) {
  std::filesystem::path p(file);
  if (p.is_absolute()) return file;
  return (std::filesystem::path(dir) / p).string();
}

const char* kSide[2] = {"l", "r"};

void TruthHeader(std::ostream& o) {
  o << "time_s,position_m,speed_mps,curvature_1pm,tractive_force_N,resistance_N";
  for (int k = 1; k <= rv::kAxles; ++k) {
    o << ",axle" << k << "_y_m,axle" << k << "_psi_rad,axle" << k << "_shaft_torque_Nm,axle" << k
      << "_rail_condition,axle" << k << "_mu_max,axle" << k << "_creep_opt";
    for (int s = 0; s < 2; ++s) {
      const std::string w = "wheel" + std::to_string(k) + kSide[s] + "_";
      o << "," << w << "sx," << w << "sy," << w << "spin_1pm," << w << "fx_N," << w << "fy_N," << w
        << "load_N";
    }
  }
  o << ",bogie1_steering_angle_rad,bogie2_steering_angle_rad\n";
}

struct Truth {
  double mu_max_mean = 0.0;
};

Truth TruthRow(std::ostream& o, const rv::Simulator& sim, const rv::ModelDiagnostics& d) {
  const auto x = sim.State();
  const auto& model = sim.Model();
  const double v = x[SI::kSpeed];
  Truth t;
  o << io::FormatNumber(sim.Time()) << ',' << io::FormatNumber(x[SI::kPosition]) << ','
    << io::FormatNumber(v) << ','
    << io::FormatNumber(model.GetTrack().At(x[SI::kPosition]).curvature_1pm) << ','
    << io::FormatNumber(d.tractive_force_N) << ',' << io::FormatNumber(d.resistance_N);
  for (int k = 0; k < rv::kAxles; ++k) {
    const auto opt = model.AxleAvailableAdhesion(d, k, v);
    const double mu = opt.mu_max;
    t.mu_max_mean += mu / rv::kAxles;
    o << ',' << io::FormatNumber(x[SI::WheelsetY(k)]) << ','
      << io::FormatNumber(x[SI::WheelsetPsi(k)]) << ',' << io::FormatNumber(d.shaft_torque_Nm[k])
      << ',' << model.Rail().Zone(d.wheels[2 * k].zone).name << ',' << io::FormatNumber(mu) << ','
      << io::FormatNumber(opt.creep_opt);
    for (int s = 0; s < 2; ++s) {
      const auto& w = d.wheels[2 * k + s];
      o << ',' << io::FormatNumber(w.creep.sx) << ',' << io::FormatNumber(w.creep.sy) << ','
        << io::FormatNumber(w.creep.spin_1pm) << ',' << io::FormatNumber(w.force.fx_N) << ','
        << io::FormatNumber(w.force.fy_N) << ',' << io::FormatNumber(w.load_N);
    }
  }
  o << ',' << io::FormatNumber(d.steering_angle_rad[0]) << ','
    << io::FormatNumber(d.steering_angle_rad[1]) << '\n';
  return t;
}

bool Gnuplot(const std::string& script_path, std::ostream& log) {
  const std::string cmd = "gnuplot '" + script_path + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) log << "gnuplot failed (" << rc << ") on " << script_path << "\n";
  return rc == 0;
}

void PlotRun(const config::Scenario& s, const std::string& dir, const std::string& truth,
             std::ostream& log) {
  const std::string gp = Join(dir, s.name + ".gp");
  std::ofstream g(gp);
  g << "set datafile separator ','\nset terminal pngcairo size 1000,1100 font ',10'\n"
    << "set output '" << Join(dir, s.name + ".png") << "'\n"
    << "set multiplot layout 4,1 title '" << s.name << "'\nset grid\nset key outside right\n"
    << "set xlabel 'time [s]'\n"
    << "set ylabel 'torque [kN m]'\nplot '" << truth
    << "' u 1:($9/1000) w l t 'shaft 1', '' u 1:($27/1000) w l t 'shaft 2', '' u 1:($45/1000) w l "
       "t 'shaft 3'\n"
    << "set ylabel 'F_x [kN]'\nplot '" << truth
    << "' u 1:($16/1000) w l t 'w1 left', '' u 1:($22/1000) w l t 'w1 right', "
       "'' u 1:($34/1000) w l t 'w2 left', '' u 1:($40/1000) w l t 'w2 right'\n"
    << "set ylabel 'y [mm]'\nplot '" << truth
    << "' u 1:($7*1000) w l t 'wheelset 1', '' u 1:($25*1000) w l t 'wheelset 2'\n"
    << "set ylabel 'steering [mrad]'\nplot '" << truth
    << "' u 1:($79*1000) w l t 'bogie 1', '' u 1:($80*1000) w l t 'bogie 2'\n"
    << "unset multiplot\n"
    << "set terminal pngcairo size 700,500 font ',10'\nset output '"
    << Join(dir, s.name + "-steering.png") << "'\nset multiplot layout 1,1\n"
    << "set xlabel 'tractive force of bogie 1 [kN]'\nset ylabel 'steering angle [mrad]'\n"
    << "plot '" << truth
    << "' u (($16+$22+$34+$40)/1000):($79*1000) w l t 'bogie 1'\nunset multiplot\n";
  g.close();
  Gnuplot(gp, log);
}

void ControlHeader(std::ostream& o, const std::vector<int>& driven) {
  o << "time_s,position_m,speed_mps,demand_N";
  for (int a : driven) {
    const std::string p = ",axle" + std::to_string(a) + "_";
    o << p << "motor_torque_Nm" << p << "creep" << p << "creep_setpoint" << p << "gradient" << p
      << "adhesion_limit_Nm" << p << "active_limits";
  }
  o << '\n';
}

void ControlRow(std::ostream& o, const ClosedLoopStep& st, double position_m, double speed_mps) {
  o << io::FormatNumber(st.measured.time_s) << ',' << io::FormatNumber(position_m) << ','
    << io::FormatNumber(speed_mps) << ',' << io::FormatNumber(st.control.demand_N);
  for (const auto& a : st.control.axles) {
    o << ',' << io::FormatNumber(a.motor_torque_Nm) << ',' << io::FormatNumber(a.adhesion.creep)
      << ',' << io::FormatNumber(a.adhesion.creep_setpoint) << ','
      << io::FormatNumber(a.adhesion.gradient) << ','
      << io::FormatNumber(a.adhesion.adhesion_limit_Nm) << ',' << a.active_limits;
  }
  o << '\n';
}

// Seed Fig. 11 panels over distance: speed, rotor (motor) torques of the first two driven axles,
// longitudinal and lateral forces of the first wheelset, steering angles of both bogies; and a
// zoom of the rotor torques and the creep against its set-point and the optimum.
void PlotClosedLoop(const config::Scenario& s, const std::string& dir, const std::string& truth,
                    const std::string& control, std::size_t driven_count, std::ostream& log) {
  const std::string gp = Join(dir, s.name + "-closed-loop.gp");
  const int tq2 = driven_count > 1 ? 11 : 5;  // motor torque column of the second driven axle
  const int cr2 = tq2 + 1;
  const double t_zoom = std::max(0.0, 0.5 * s.duration_s);
  std::ofstream g(gp);
  g << "set datafile separator ','\nset grid\nset key outside right\n"
    << "set terminal pngcairo size 1000,1300 font ',10'\n"
    << "set output '" << Join(dir, s.name + "-fig11.png") << "'\n"
    << "set multiplot layout 5,1 title '" << s.name << " (over distance)'\n"
    << "set xlabel 'distance [m]'\n"
    << "set ylabel 'speed [km/h]'\nplot '" << truth << "' u 2:($3*3.6) w l t 'locomotive'\n"
    << "set ylabel 'rotor torque [kN m]'\nplot '" << control
    << "' every 2 u 2:($5/1000) w l lw 0.5 t 'rotor 1', '' every 2 u 2:($" << tq2
    << "/1000) w l lw 0.5 t 'rotor 2'\n"
    << "set ylabel 'F_x wheelset 1 [kN]'\nplot '" << truth
    << "' u 2:($16/1000) w l t 'left', '' u 2:($22/1000) w l t 'right'\n"
    << "set ylabel 'F_y wheelset 1 [kN]'\nplot '" << truth
    << "' u 2:($17/1000) w l t 'left', '' u 2:($23/1000) w l t 'right'\n"
    << "set ylabel 'steering [mrad]'\nplot '" << truth
    << "' u 2:($79*1000) w l t 'bogie 1', '' u 2:($80*1000) w l t 'bogie 2'\n"
    << "unset multiplot\n"
    << "set terminal pngcairo size 1000,700 font ',10'\n"
    << "set output '" << Join(dir, s.name + "-detail.png") << "'\n"
    << "set multiplot layout 2,1 title '" << s.name << ": test signal and creep'\n"
    << "set xlabel 'time [s]'\nset xrange [" << t_zoom << ":" << t_zoom + 1.0 << "]\n"
    << "set ylabel 'rotor torque [kN m]'\nplot '" << control
    << "' u 1:($5/1000) w l t 'rotor 1', '' u 1:($" << tq2 << "/1000) w l t 'rotor 2'\n"
    << "set xrange [*:*]\nset ylabel 'creep [-]'\nplot '" << control
    << "' every 10 u 1:6 w l t 'creep axle 1 (controller)', '' every 10 u 1:7 w l t "
       "'set-point axle 1', '' every 10 u 1:"
    << cr2 << " w l t 'creep axle 2 (controller)', '" << truth
    << "' u 1:12 w l lw 2 t 'optimum axle 1 (truth)'\n"
    << "unset multiplot\n";
  g.close();
  Gnuplot(gp, log);
}

}  // namespace

RunSummary RunScenario(const config::Scenario& s, const RunOptions& opt, std::ostream& log) {
  RunSummary sum;
  std::filesystem::create_directories(opt.out_dir);
  rv::VehicleModel model(s.vehicle, s.track, s.rail, s.model);
  auto start = config::InitialState(s, model, s.TorqueAt(0.0));
  if (start.equilibrium_failed) {
    log << "warning: no curving equilibrium at the start, starting centred\n";
  }
  std::vector<double> x0 = std::move(start.state);
  std::optional<rv::Simulator> open_loop;
  std::optional<ClosedLoopRun> loop;
  if (s.controller) {
    loop.emplace(rv::Simulator(model, x0, 0.0, s.solver), s.sensors, *s.controller);
  } else {
    open_loop.emplace(model, x0, 0.0, s.solver);
  }
  rv::Simulator& sim = loop ? loop->Sim() : *open_loop;
  rv::SensorModel sensors(s.sensors, s.vehicle);

  sum.run_csv = Join(opt.out_dir, s.run_csv);
  sum.truth_csv = Join(opt.out_dir, s.truth_csv);
  if (loop) sum.control_csv = Join(opt.out_dir, s.name + "-control.csv");
  // Outputs never overwrite an input (the scenario, the vehicle file) nor each other; they are
  // written to temporary files and renamed once complete (io::SafeOutputFile). A write error
  // throws io::OutputError naming the file and the cause.
  io::CheckOutputs({sum.run_csv, sum.truth_csv, sum.control_csv}, opt.inputs);
  io::SafeOutputFile run_file(sum.run_csv, opt.inputs);
  io::SafeOutputFile truth_file(sum.truth_csv, opt.inputs);
  std::optional<io::SafeOutputFile> control_file;
  if (loop) control_file.emplace(sum.control_csv, opt.inputs);
  std::ostream& run_out = run_file.stream();
  std::ostream& truth_out = truth_file.stream();
  io::RunLayout layout;
  layout.axle_count = rv::kAxles;
  layout.vehicle_speed = s.sensors.radar;
  layout.position = true;
  layout.rotor_speed = true;
  layout.truth = true;
  io::RunMetadata meta;
  meta.Set("vehicle", s.vehicle_ref);
  meta.Set("train_mass_kg", io::FormatNumber(s.vehicle.total_mass_kg + s.vehicle.trailing_mass_kg));
  meta.Set("source", s.source.empty() ? "railtwin-sim " + s.name : s.source);
  io::RunWriter writer(run_out, layout, meta);
  TruthHeader(truth_out);
  std::ostream& control_out = control_file ? control_file->stream() : run_out;
  if (loop) ControlHeader(control_out, loop->DrivenAxles());

  const rv::TorqueFunction torque = [&s](double t, std::span<const double>) {
    return s.TorqueAt(t);
  };
  const long n = std::lround(s.duration_s / s.sample_period_s);
  const long truth_every = std::max(1L, std::lround(s.truth_period_s / s.sample_period_s));
  const auto t0 = Clock::now();
  const std::clock_t cpu0 = std::clock();
  auto last_progress = t0;
  io::RunSample row;
  row.axles.resize(rv::kAxles);
  double util_sum = 0.0;
  long util_count = 0;
  for (long i = 0; i <= n; ++i) {
    if (i > 0) {
      const auto a0 = Clock::now();
      // Output instants i * dt (no accumulation of rounding in the time column).
      const double target = static_cast<double>(i) * s.sample_period_s;
      const double pos0 = sim.State()[SI::kPosition];
      const double v0 = sim.State()[SI::kSpeed];
      const auto r =
          loop ? loop->Step(target - sim.Time()).result : sim.Advance(torque, target - sim.Time());
      if (loop) ControlRow(control_out, loop->Last(), pos0, v0);
      sum.model_wall_s += std::chrono::duration<double>(Clock::now() - a0).count();
      if (!r.ok) {
        sum.ok = false;
        sum.message = r.message;
        break;
      }
    }
    const double t = sim.Time();
    const auto x = sim.State();
    const auto meas = loop ? loop->Measure() : sensors.Sample(t, x, s.TorqueAt(t));
    const auto d = sim.Diagnose();
    row.time_s = t;
    row.vehicle_speed_mps = meas.reference_speed_mps.value_or(io::kMissing);
    row.position_m = x[SI::kPosition];
    row.true_vehicle_speed_mps = x[SI::kSpeed];
    row.true_mu_max = io::kMissing;
    for (int k = 0; k < rv::kAxles; ++k) {
      auto& a = row.axles[static_cast<std::size_t>(k)];
      a.speed_radps = meas.axle_speed_radps[k];
      a.torque_Nm = meas.torque_Nm[k];
      a.rotor_speed_radps = meas.rotor_speed_radps[k];
      a.true_force_N = d.wheels[2 * k].force.fx_N + d.wheels[2 * k + 1].force.fx_N;
    }
    if (i % truth_every == 0) {
      row.true_mu_max = TruthRow(truth_out, sim, d).mu_max_mean;
      if (loop && t >= kUtilisationFrom_s) {
        const auto a = EvaluateDrivenAdhesion(sim, loop->DrivenAxles());
        util_sum += a.utilisation;
        ++util_count;
        for (double r : a.creep_ratio) sum.creep_ratio_max = std::max(sum.creep_ratio_max, r);
      }
    }
    writer.Write(row);
    if (i % 4096 == 0) run_file.Check();  // a full disk ends the run now, not at its end
    if (opt.progress && (i % 1000 == 0)) {
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() > 2.0 || i == n) {
        const double wall = std::chrono::duration<double>(now - t0).count();
        log << "t = " << std::fixed << std::setprecision(1) << t << " / " << s.duration_s << " s ("
            << std::setprecision(0) << 100.0 * t / s.duration_s << " %), " << std::setprecision(0)
            << (wall > 0 ? t / wall : 0.0) << "x real time\n"
            << std::defaultfloat;
        last_progress = now;
      }
    }
  }
  const auto t1 = Clock::now();
  sum.simulated_s = sim.Time();
  sum.wall_s = std::chrono::duration<double>(t1 - t0).count();
  sum.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  sum.realtime_factor = sum.wall_s > 0.0 ? sum.simulated_s / sum.wall_s : 0.0;
  if (util_count > 0) sum.utilisation_mean = util_sum / static_cast<double>(util_count);
  const auto st = sim.Stats();
  sum.steps = st.steps;
  sum.rhs_evals = st.rhs_evals;
  // Committed also after an integrator failure: the rows up to it are complete and tell where
  // it failed; the tool still exits non-zero with the message.
  run_file.Commit();
  truth_file.Commit();
  if (control_file) control_file->Commit();
  if (opt.plot) {
    if (loop) {
      PlotClosedLoop(s, opt.out_dir, sum.truth_csv, sum.control_csv, loop->DrivenAxles().size(),
                     log);
    } else {
      PlotRun(s, opt.out_dir, sum.truth_csv, log);
    }
  }
  return sum;
}

int RunFig8(const RunOptions& opt, std::ostream& log) {
  std::filesystem::create_directories(opt.out_dir);
  const auto p = rv::Re460();
  rv::CurvingCase c;
  c.radius_m = 300.0;
  c.speed_mps = 87.7 / 3.6;
  c.cant_m = rv::CantFor(p, c.radius_m, c.speed_mps, 1.0);
  c.rail = contact::NamedParameterSet("sbb460-wet-40kmh");
  const std::string csv = Join(opt.out_dir, "fig8.csv");
  std::ofstream o(csv);
  o << "lateral_load_transfer,bogie_tractive_force_N,w1_inner_fx_N,w1_outer_fx_N,w2_inner_fx_N,"
       "w2_outer_fx_N,w1_inner_fy_N,w1_outer_fy_N,w2_inner_fy_N,w2_outer_fy_N,"
       "steering_angle_rad,w1_y_m,w2_y_m\n";
  const double q = p.StaticWheelLoad();
  int converged = 0;
  for (int llt = 0; llt < 2; ++llt) {
    c.options.lateral_load_transfer = llt == 1;
    std::vector<double> guess;
    for (int i = 0; i <= 40; ++i) {
      const double mu = 0.25 * i / 40.0;
      const double tq = mu * 2.0 * q * p.contact.wheel_radius_m;
      c.torque_Nm = {tq, tq, 0.0, 0.0};
      const auto r = rv::SolveCurvingEquilibrium(p, c, guess.empty() ? nullptr : &guess);
      if (!r.converged) break;
      ++converged;
      guess = r.state;
      const auto& w = r.diag.wheels;
      // Left curve: even index = left = inner wheel.
      o << llt << ','
        << io::FormatNumber(w[0].force.fx_N + w[1].force.fx_N + w[2].force.fx_N + w[3].force.fx_N);
      for (int k : {0, 1, 2, 3}) o << ',' << io::FormatNumber(w[k].force.fx_N);
      for (int k : {0, 1, 2, 3}) o << ',' << io::FormatNumber(w[k].force.fy_N);
      o << ',' << io::FormatNumber(r.diag.steering_angle_rad[0]) << ','
        << io::FormatNumber(r.state[SI::WheelsetY(0)]) << ','
        << io::FormatNumber(r.state[SI::WheelsetY(1)]) << '\n';
    }
    o << "\n\n";  // gnuplot data blocks
  }
  o.close();
  log << "fig8: " << converged << " equilibria written to " << csv << "\n";
  if (opt.plot) {
    const std::string gp = Join(opt.out_dir, "fig8.gp");
    std::ofstream g(gp);
    g << "set datafile separator ','\nset terminal pngcairo size 1000,900 font ',10'\n"
      << "set output '" << Join(opt.out_dir, "fig8.png") << "'\n"
      << "set multiplot layout 3,2 title 'Quasi-static curving, R = 300 m, 87.7 km/h, "
         "a_{lat} = 1.0 m/s^2, wet rail (left: equal wheel loads, right: with lateral load "
         "transfer)'\nset grid\nset xlabel 'tractive force of the bogie [kN]'\nset key left top\n";
    for (int row = 0; row < 3; ++row) {
      for (int b = 0; b < 2; ++b) {
        const std::string src = "'" + csv + "' index " + std::to_string(b);
        if (row == 0) {
          g << "set ylabel 'F_x [kN]'\nplot " << src
            << " u ($2/1000):($3/1000) w lp pt 7 ps 0.4 t 'ws1 inner', " << src
            << " u ($2/1000):($4/1000) w lp pt 7 ps 0.4 t 'ws1 outer', " << src
            << " u ($2/1000):($5/1000) w lp pt 7 ps 0.4 t 'ws2 inner', " << src
            << " u ($2/1000):($6/1000) w lp pt 7 ps 0.4 t 'ws2 outer'\n";
        } else if (row == 1) {
          g << "set ylabel 'F_y [kN]'\nplot " << src
            << " u ($2/1000):($7/1000) w lp pt 7 ps 0.4 t 'ws1 inner', " << src
            << " u ($2/1000):($8/1000) w lp pt 7 ps 0.4 t 'ws1 outer', " << src
            << " u ($2/1000):($9/1000) w lp pt 7 ps 0.4 t 'ws2 inner', " << src
            << " u ($2/1000):($10/1000) w lp pt 7 ps 0.4 t 'ws2 outer'\n";
        } else {
          g << "set ylabel 'steering angle [mrad]'\nplot " << src
            << " u ($2/1000):($11*1000) w lp pt 7 ps 0.4 t 'bogie 1'\n";
        }
      }
    }
    g << "unset multiplot\n";
    g.close();
    Gnuplot(gp, log);
  }
  return converged;
}

}  // namespace railtwin::sim
