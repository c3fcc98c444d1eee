// Reference timing of Pinocchio's ABA (and CRBA + NLE + Cholesky) for the
// planar n-link pendulum chain of models/n_link_pendulum_4.kane (n identical
// uniform rods, m = 1 kg, l = 1 m, g = 9.81 m/s^2 along -N.y, q_i relative
// angles about z).  Built and run by nlink.py; see README.md.
//
// usage:  pin_aba_bench N check        < states   (K, then K lines of 2N numbers)
//         pin_aba_bench N bench REPS ITERS        (prints one JSON object)
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

using namespace pinocchio;

// Arguments are passed as Eigen::Ref<const VectorXd>: those are the types for
// which the wheel's libpinocchio_default.so holds explicit instantiations, so
// that, compiled with -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, the library's
// aba/crba/nonLinearEffects are called; compiled without it, g++ instantiates
// the same templates from the headers.
typedef Eigen::Ref<const Eigen::VectorXd> CRef;

static Model build_chain(int n) {
  const double m = 1.0, l = 1.0;
  Model model;
  JointIndex parent = 0;
  for (int i = 0; i < n; ++i) {
    SE3 placement = SE3::Identity();
    if (i > 0) placement.translation() = Eigen::Vector3d(0.0, -l, 0.0);
    JointIndex jid = model.addJoint(parent, JointModelRZ(), placement,
                                    "j" + std::to_string(i + 1));
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    I(0, 0) = m * l * l / 12.0;  // about x through the centre
    I(2, 2) = m * l * l / 12.0;  // about z through the centre
    // about the rod's own (y) axis: 0
    model.appendBodyToJoint(jid, Inertia(m, Eigen::Vector3d(0.0, -l / 2.0, 0.0), I),
                            SE3::Identity());
    parent = jid;
  }
  model.gravity = Motion(Eigen::Vector3d(0.0, -9.81, 0.0), Eigen::Vector3d::Zero());
  return model;
}

static double now_wall() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}
static double now_cpu() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double urand() {  // xorshift64*, uniform in [0, 1)
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return (double)((rng_state * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

volatile double sink;

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: %s N check|bench [REPS ITERS]\n", argv[0]);
    return 2;
  }
  const int n = atoi(argv[1]);
  Model model = build_chain(n);
  Data data(model);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);

  if (!strcmp(argv[2], "check")) {
    int K;
    if (scanf("%d", &K) != 1) return 1;
    for (int k = 0; k < K; ++k) {
      Eigen::VectorXd q(n), v(n);
      for (int i = 0; i < n; ++i) scanf("%lf", &q[i]);
      for (int i = 0; i < n; ++i) scanf("%lf", &v[i]);
      Eigen::VectorXd a1 = aba(model, data, CRef(q), CRef(v), CRef(tau));
      crba(model, data, CRef(q));
      data.M.triangularView<Eigen::StrictlyLower>() =
          data.M.transpose().triangularView<Eigen::StrictlyLower>();
      Eigen::VectorXd f = -nonLinearEffects(model, data, CRef(q), CRef(v));
      Eigen::VectorXd a2 = data.M.llt().solve(f);
      for (int i = 0; i < n; ++i) printf("%.17g ", a1[i]);
      for (int i = 0; i < n; ++i) printf("%.17g ", a2[i]);
      printf("\n");
    }
    return 0;
  }

  const int reps = argc > 3 ? atoi(argv[3]) : 50;
  const int iters = argc > 4 ? atoi(argv[4]) : 20;
  const int S = 256;
  std::vector<Eigen::VectorXd> qs(S), vs(S);
  for (int s = 0; s < S; ++s) {
    qs[s].resize(n);
    vs[s].resize(n);
    for (int i = 0; i < n; ++i) qs[s][i] = -3.14159 + 6.28318 * urand();
    for (int i = 0; i < n; ++i) vs[s][i] = -2.0 + 4.0 * urand();
  }
  Eigen::VectorXd f(n), a(n);

  // kind 0: aba; kind 1: crba + nonLinearEffects + cholesky::decompose/solve
  std::vector<double> wall[2], cpu[2];
  for (int r = 0; r < reps; ++r) {
    for (int kind = 0; kind < 2; ++kind) {
      double acc = 0.0;
      double w0 = now_wall(), c0 = now_cpu();
      for (int it = 0; it < iters; ++it) {
        for (int s = 0; s < S; ++s) {
          if (kind == 0) {
            acc += aba(model, data, CRef(qs[s]), CRef(vs[s]), CRef(tau))[n - 1];
          } else {
            crba(model, data, CRef(qs[s]));
            a = -nonLinearEffects(model, data, CRef(qs[s]), CRef(vs[s]));
            cholesky::decompose(model, data);
            cholesky::solve(model, data, a);
            acc += a[n - 1];
          }
        }
      }
      double w1 = now_wall(), c1 = now_cpu();
      sink = acc;
      const double calls = (double)iters * S;
      wall[kind].push_back((w1 - w0) / calls * 1e9);
      cpu[kind].push_back((c1 - c0) / calls * 1e9);
    }
  }
  auto stats = [](std::vector<double> v, double &mn, double &med) {
    std::sort(v.begin(), v.end());
    mn = v.front();
    med = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  const char *names[2] = {"aba", "crba_nle_chol"};
  printf("{\"n\": %d, \"reps\": %d, \"calls_per_rep\": %d", n, reps, iters * S);
  for (int kind = 0; kind < 2; ++kind) {
    double wmin, wmed, cmin, cmed;
    stats(wall[kind], wmin, wmed);
    stats(cpu[kind], cmin, cmed);
    printf(", \"%s\": {\"wall_ns_min\": %.2f, \"wall_ns_median\": %.2f, "
           "\"cpu_ns_min\": %.2f, \"cpu_ns_median\": %.2f}",
           names[kind], wmin, wmed, cmin, cmed);
  }
  printf("}\n");
  return 0;
}
