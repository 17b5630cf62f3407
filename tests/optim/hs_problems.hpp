#pragma once
// Test problems of Hock & Schittkowski (1981), "Test Examples for Nonlinear Programming Codes",
// Lecture Notes in Economics and Mathematical Systems 187, Springer (problem numbers, starting
// points and optima as published there; irrational optima are given in the closed form the
// book derives), plus the Rosenbrock function (Rosenbrock 1960) and the extended Rosenbrock
// function of Moré, Garbow & Hillstrom (1981), ACM TOMS 7(1), problem 21.
//
// HS writes inequalities as g_HS(x) >= 0; here they are g(x) = -g_HS(x) <= 0 (seed eq. 4c).
// Each problem carries start(), solution(), optimum and a name, and implements the SqpSolver
// problem interface.

#include "optim/types.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>

namespace pkc::test::hs {

using optim::Matrix;
using optim::Vector;

inline constexpr double inf = std::numeric_limits<double>::infinity();

template <int n>
Vector<n> vec(std::initializer_list<double> values)
{
  Vector<n> v;
  int i = 0;
  for (const double x : values) {
    v(i++) = x;
  }
  return v;
}

template <int n>
void unbounded(Vector<n>& lower, Vector<n>& upper)
{
  lower.setConstant(-inf);
  upper.setConstant(inf);
}

// 100 (x2 - x1^2)^2 + (1 - x1)^2 and its gradient, shared by several HS problems.
inline double rosenbrock(double x1, double x2) { return 100.0 * (x2 - x1 * x1) * (x2 - x1 * x1) + (1.0 - x1) * (1.0 - x1); }
inline double rosenbrock_d1(double x1, double x2) { return -400.0 * x1 * (x2 - x1 * x1) - 2.0 * (1.0 - x1); }
inline double rosenbrock_d2(double x1, double x2) { return 200.0 * (x2 - x1 * x1); }

// Common shape of the problems with two variables and a Rosenbrock objective.
template <int ne, int ni>
struct RosenbrockObjective {
  static constexpr int num_variables = 2;
  static constexpr int num_equality = ne;
  static constexpr int num_inequality = ni;
  static double objective(const Vector<2>& x) { return rosenbrock(x(0), x(1)); }
  static void objective_gradient(const Vector<2>& x, Vector<2>& g)
  {
    g(0) = rosenbrock_d1(x(0), x(1));
    g(1) = rosenbrock_d2(x(0), x(1));
  }
};

struct Rosenbrock {
  static constexpr const char* name = "Rosenbrock";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 0;
  static Vector<2> start() { return vec<2>({-1.2, 1.0}); }
  static Vector<2> solution() { return vec<2>({1.0, 1.0}); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = rosenbrock(x(0), x(1));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<0, 2>&, Matrix<0, 2>&)
  {
    g(0) = rosenbrock_d1(x(0), x(1));
    g(1) = rosenbrock_d2(x(0), x(1));
    return true;
  }
};

// Moré, Garbow & Hillstrom problem 21, n = 10: sum of n/2 decoupled Rosenbrock pairs.
struct ExtendedRosenbrock10 {
  static constexpr const char* name = "ExtRosenbrock10";
  static constexpr int num_variables = 10, num_equality = 0, num_inequality = 0;
  static Vector<10> start()
  {
    Vector<10> x;
    for (int i = 0; i < 10; i += 2) {
      x(i) = -1.2;
      x(i + 1) = 1.0;
    }
    return x;
  }
  static Vector<10> solution() { return Vector<10>::Ones(); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<10>& l, Vector<10>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<10>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = 0.0;
    for (int i = 0; i < 10; i += 2) {
      f += rosenbrock(x(i), x(i + 1));
    }
    return true;
  }
  bool evaluate_gradients(const Vector<10>& x, Vector<10>& g, Matrix<0, 10>&, Matrix<0, 10>&)
  {
    for (int i = 0; i < 10; i += 2) {
      g(i) = rosenbrock_d1(x(i), x(i + 1));
      g(i + 1) = rosenbrock_d2(x(i), x(i + 1));
    }
    return true;
  }
};

struct Hs001 : RosenbrockObjective<0, 0> {
  static constexpr const char* name = "HS001";
  static Vector<2> start() { return vec<2>({-2.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({1.0, 1.0}); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-inf, -1.5});
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = objective(x);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<0, 2>&, Matrix<0, 2>&)
  {
    objective_gradient(x, g);
    return true;
  }
};

struct Hs002 : RosenbrockObjective<0, 0> {
  static constexpr const char* name = "HS002";
  static Vector<2> start() { return vec<2>({-2.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({1.224370749, 1.5}); }
  static constexpr double optimum = 0.0504261879;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-inf, 1.5});
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = objective(x);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<0, 2>&, Matrix<0, 2>&)
  {
    objective_gradient(x, g);
    return true;
  }
};

struct Hs003 {
  static constexpr const char* name = "HS003";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 0;
  static Vector<2> start() { return vec<2>({10.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({0.0, 0.0}); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-inf, 0.0});
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = x(1) + 1e-5 * (x(1) - x(0)) * (x(1) - x(0));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<0, 2>&, Matrix<0, 2>&)
  {
    g(0) = -2e-5 * (x(1) - x(0));
    g(1) = 1.0 + 2e-5 * (x(1) - x(0));
    return true;
  }
};

struct Hs004 {
  static constexpr const char* name = "HS004";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 0;
  static Vector<2> start() { return vec<2>({1.125, 0.125}); }
  static Vector<2> solution() { return vec<2>({1.0, 0.0}); }
  static constexpr double optimum = 8.0 / 3.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({1.0, 0.0});
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = std::pow(x(0) + 1.0, 3) / 3.0 + x(1);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<0, 2>&, Matrix<0, 2>&)
  {
    g(0) = (x(0) + 1.0) * (x(0) + 1.0);
    g(1) = 1.0;
    return true;
  }
};

struct Hs005 {
  static constexpr const char* name = "HS005";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 0;
  static Vector<2> start() { return vec<2>({0.0, 0.0}); }
  static Vector<2> solution() { return vec<2>({0.5 - std::numbers::pi / 3.0, -0.5 - std::numbers::pi / 3.0}); }
  static constexpr double optimum = -0.5 * std::numbers::sqrt3 - std::numbers::pi / 3.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-1.5, -3.0});
    u = vec<2>({4.0, 3.0});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = std::sin(x(0) + x(1)) + (x(0) - x(1)) * (x(0) - x(1)) - 1.5 * x(0) + 2.5 * x(1) + 1.0;
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<0, 2>&, Matrix<0, 2>&)
  {
    const double c = std::cos(x(0) + x(1));
    g(0) = c + 2.0 * (x(0) - x(1)) - 1.5;
    g(1) = c - 2.0 * (x(0) - x(1)) + 2.5;
    return true;
  }
};

struct Hs006 {
  static constexpr const char* name = "HS006";
  static constexpr int num_variables = 2, num_equality = 1, num_inequality = 0;
  static Vector<2> start() { return vec<2>({-1.2, 1.0}); }
  static Vector<2> solution() { return vec<2>({1.0, 1.0}); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<1>& c, Vector<0>&)
  {
    f = (1.0 - x(0)) * (1.0 - x(0));
    c(0) = 10.0 * (x(1) - x(0) * x(0));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<1, 2>& dc, Matrix<0, 2>&)
  {
    g = vec<2>({-2.0 * (1.0 - x(0)), 0.0});
    dc << -20.0 * x(0), 10.0;
    return true;
  }
};

struct Hs007 {
  static constexpr const char* name = "HS007";
  static constexpr int num_variables = 2, num_equality = 1, num_inequality = 0;
  static Vector<2> start() { return vec<2>({2.0, 2.0}); }
  static Vector<2> solution() { return vec<2>({0.0, std::numbers::sqrt3}); }
  static constexpr double optimum = -std::numbers::sqrt3;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<1>& c, Vector<0>&)
  {
    f = std::log(1.0 + x(0) * x(0)) - x(1);
    c(0) = (1.0 + x(0) * x(0)) * (1.0 + x(0) * x(0)) + x(1) * x(1) - 4.0;
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& g, Matrix<1, 2>& dc, Matrix<0, 2>&)
  {
    g = vec<2>({2.0 * x(0) / (1.0 + x(0) * x(0)), -1.0});
    dc << 4.0 * x(0) * (1.0 + x(0) * x(0)), 2.0 * x(1);
    return true;
  }
};

struct Hs010 {
  static constexpr const char* name = "HS010";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 1;
  static Vector<2> start() { return vec<2>({-10.0, 10.0}); }
  static Vector<2> solution() { return vec<2>({0.0, 1.0}); }
  static constexpr double optimum = -1.0;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = x(0) - x(1);
    g(0) = -(-3.0 * x(0) * x(0) + 2.0 * x(0) * x(1) - x(1) * x(1) + 1.0);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<1, 2>& dg)
  {
    gf = vec<2>({1.0, -1.0});
    dg << 6.0 * x(0) - 2.0 * x(1), -2.0 * x(0) + 2.0 * x(1);
    return true;
  }
};

// x1* is the real root of 2 x1^3 + x1 - 5 = 0 (the constraint active, x2 = x1^2).
struct Hs011 {
  static constexpr const char* name = "HS011";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 1;
  static Vector<2> start() { return vec<2>({4.9, 0.1}); }
  static Vector<2> solution() { return vec<2>({1.234772825, 1.524663929}); }
  static constexpr double optimum = -8.498464223;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = (x(0) - 5.0) * (x(0) - 5.0) + x(1) * x(1) - 25.0;
    g(0) = x(0) * x(0) - x(1);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<1, 2>& dg)
  {
    gf = vec<2>({2.0 * (x(0) - 5.0), 2.0 * x(1)});
    dg << 2.0 * x(0), -1.0;
    return true;
  }
};

struct Hs012 {
  static constexpr const char* name = "HS012";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 1;
  static Vector<2> start() { return vec<2>({0.0, 0.0}); }
  static Vector<2> solution() { return vec<2>({2.0, 3.0}); }
  static constexpr double optimum = -30.0;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = 0.5 * x(0) * x(0) + x(1) * x(1) - x(0) * x(1) - 7.0 * x(0) - 7.0 * x(1);
    g(0) = 4.0 * x(0) * x(0) + x(1) * x(1) - 25.0;
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<1, 2>& dg)
  {
    gf = vec<2>({x(0) - x(1) - 7.0, 2.0 * x(1) - x(0) - 7.0});
    dg << 8.0 * x(0), 2.0 * x(1);
    return true;
  }
};

struct Hs014 {
  static constexpr const char* name = "HS014";
  static constexpr int num_variables = 2, num_equality = 1, num_inequality = 1;
  static Vector<2> start() { return vec<2>({2.0, 2.0}); }
  static Vector<2> solution() { return vec<2>({0.5 * (std::sqrt(7.0) - 1.0), 0.25 * (std::sqrt(7.0) + 1.0)}); }
  static constexpr double optimum = 1.3934649806878;  // 9 - 2.875 sqrt(7)
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<1>& c, Vector<1>& g)
  {
    f = (x(0) - 2.0) * (x(0) - 2.0) + (x(1) - 1.0) * (x(1) - 1.0);
    c(0) = x(0) - 2.0 * x(1) + 1.0;
    g(0) = 0.25 * x(0) * x(0) + x(1) * x(1) - 1.0;
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<1, 2>& dc, Matrix<1, 2>& dg)
  {
    gf = vec<2>({2.0 * (x(0) - 2.0), 2.0 * (x(1) - 1.0)});
    dc << 1.0, -2.0;
    dg << 0.5 * x(0), 2.0 * x(1);
    return true;
  }
};

struct Hs015 : RosenbrockObjective<0, 2> {
  static constexpr const char* name = "HS015";
  static Vector<2> start() { return vec<2>({-2.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({0.5, 2.0}); }
  static constexpr double optimum = 306.5;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l.setConstant(-inf);
    u = vec<2>({0.5, inf});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = objective(x);
    g(0) = -(x(0) * x(1) - 1.0);
    g(1) = -(x(0) + x(1) * x(1));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<2, 2>& dg)
  {
    objective_gradient(x, gf);
    dg << -x(1), -x(0), -1.0, -2.0 * x(1);
    return true;
  }
};

struct Hs016 : RosenbrockObjective<0, 2> {
  static constexpr const char* name = "HS016";
  static Vector<2> start() { return vec<2>({-2.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({0.5, 0.25}); }
  static constexpr double optimum = 0.25;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-0.5, -inf});
    u = vec<2>({0.5, 1.0});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = objective(x);
    g(0) = -(x(0) + x(1) * x(1));
    g(1) = -(x(0) * x(0) + x(1));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<2, 2>& dg)
  {
    objective_gradient(x, gf);
    dg << -1.0, -2.0 * x(1), -2.0 * x(0), -1.0;
    return true;
  }
};

struct Hs017 : RosenbrockObjective<0, 2> {
  static constexpr const char* name = "HS017";
  static Vector<2> start() { return vec<2>({-2.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({0.0, 0.0}); }
  static constexpr double optimum = 1.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-0.5, -inf});
    u = vec<2>({0.5, 1.0});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = objective(x);
    g(0) = -(x(1) * x(1) - x(0));
    g(1) = -(x(0) * x(0) - x(1));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<2, 2>& dg)
  {
    objective_gradient(x, gf);
    dg << 1.0, -2.0 * x(1), -2.0 * x(0), 1.0;
    return true;
  }
};

struct Hs018 {
  static constexpr const char* name = "HS018";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 2;
  static Vector<2> start() { return vec<2>({2.0, 2.0}); }
  static Vector<2> solution() { return vec<2>({std::sqrt(250.0), std::sqrt(2.5)}); }
  static constexpr double optimum = 5.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({2.0, 0.0});
    u = vec<2>({50.0, 50.0});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = 0.01 * x(0) * x(0) + x(1) * x(1);
    g(0) = -(x(0) * x(1) - 25.0);
    g(1) = -(x(0) * x(0) + x(1) * x(1) - 25.0);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<2, 2>& dg)
  {
    gf = vec<2>({0.02 * x(0), 2.0 * x(1)});
    dg << -x(1), -x(0), -2.0 * x(0), -2.0 * x(1);
    return true;
  }
};

// Both constraints active: x1* = 14.095 exactly, x2* = 5 - sqrt(100 - 9.095^2).
struct Hs019 {
  static constexpr const char* name = "HS019";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 2;
  static Vector<2> start() { return vec<2>({20.1, 5.84}); }
  static Vector<2> solution() { return vec<2>({14.095, 5.0 - std::sqrt(100.0 - 9.095 * 9.095)}); }
  static constexpr double optimum = -6961.81381;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({13.0, 0.0});
    u = vec<2>({100.0, 100.0});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = std::pow(x(0) - 10.0, 3) + std::pow(x(1) - 20.0, 3);
    g(0) = -((x(0) - 5.0) * (x(0) - 5.0) + (x(1) - 5.0) * (x(1) - 5.0) - 100.0);
    g(1) = (x(1) - 5.0) * (x(1) - 5.0) + (x(0) - 6.0) * (x(0) - 6.0) - 82.81;
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<2, 2>& dg)
  {
    gf = vec<2>({3.0 * (x(0) - 10.0) * (x(0) - 10.0), 3.0 * (x(1) - 20.0) * (x(1) - 20.0)});
    dg << -2.0 * (x(0) - 5.0), -2.0 * (x(1) - 5.0), 2.0 * (x(0) - 6.0), 2.0 * (x(1) - 5.0);
    return true;
  }
};

struct Hs020 : RosenbrockObjective<0, 3> {
  static constexpr const char* name = "HS020";
  static Vector<2> start() { return vec<2>({-2.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({0.5, 0.5 * std::numbers::sqrt3}); }
  static constexpr double optimum = 81.5 - 25.0 * std::numbers::sqrt3;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({-0.5, -inf});
    u = vec<2>({0.5, inf});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<3>& g)
  {
    f = objective(x);
    g(0) = -(x(0) + x(1) * x(1));
    g(1) = -(x(0) * x(0) + x(1));
    g(2) = -(x(0) * x(0) + x(1) * x(1) - 1.0);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<3, 2>& dg)
  {
    objective_gradient(x, gf);
    dg << -1.0, -2.0 * x(1), -2.0 * x(0), -1.0, -2.0 * x(0), -2.0 * x(1);
    return true;
  }
};

struct Hs021 {
  static constexpr const char* name = "HS021";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 1;
  static Vector<2> start() { return vec<2>({-1.0, -1.0}); }
  static Vector<2> solution() { return vec<2>({2.0, 0.0}); }
  static constexpr double optimum = -99.96;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l = vec<2>({2.0, -50.0});
    u = vec<2>({50.0, 50.0});
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = 0.01 * x(0) * x(0) + x(1) * x(1) - 100.0;
    g(0) = -(10.0 * x(0) - x(1) - 10.0);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<1, 2>& dg)
  {
    gf = vec<2>({0.02 * x(0), 2.0 * x(1)});
    dg << -10.0, 1.0;
    return true;
  }
};

struct Hs022 {
  static constexpr const char* name = "HS022";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 2;
  static Vector<2> start() { return vec<2>({2.0, 2.0}); }
  static Vector<2> solution() { return vec<2>({1.0, 1.0}); }
  static constexpr double optimum = 1.0;
  void bounds(Vector<2>& l, Vector<2>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = (x(0) - 2.0) * (x(0) - 2.0) + (x(1) - 1.0) * (x(1) - 1.0);
    g(0) = x(0) + x(1) - 2.0;
    g(1) = x(0) * x(0) - x(1);
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<2, 2>& dg)
  {
    gf = vec<2>({2.0 * (x(0) - 2.0), 2.0 * (x(1) - 1.0)});
    dg << 1.0, 1.0, 2.0 * x(0), -1.0;
    return true;
  }
};

struct Hs023 {
  static constexpr const char* name = "HS023";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 5;
  static Vector<2> start() { return vec<2>({3.0, 1.0}); }
  static Vector<2> solution() { return vec<2>({1.0, 1.0}); }
  static constexpr double optimum = 2.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l.setConstant(-50.0);
    u.setConstant(50.0);
  }
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<5>& g)
  {
    f = x(0) * x(0) + x(1) * x(1);
    g(0) = -(x(0) + x(1) - 1.0);
    g(1) = -(x(0) * x(0) + x(1) * x(1) - 1.0);
    g(2) = -(9.0 * x(0) * x(0) + x(1) * x(1) - 9.0);
    g(3) = -(x(0) * x(0) - x(1));
    g(4) = -(x(1) * x(1) - x(0));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<5, 2>& dg)
  {
    gf = vec<2>({2.0 * x(0), 2.0 * x(1)});
    dg << -1.0, -1.0, -2.0 * x(0), -2.0 * x(1), -18.0 * x(0), -2.0 * x(1), -2.0 * x(0), 1.0, 1.0, -2.0 * x(1);
    return true;
  }
};

struct Hs024 {
  static constexpr const char* name = "HS024";
  static constexpr int num_variables = 2, num_equality = 0, num_inequality = 3;
  static Vector<2> start() { return vec<2>({1.0, 0.5}); }
  static Vector<2> solution() { return vec<2>({3.0, std::numbers::sqrt3}); }
  static constexpr double optimum = -1.0;
  void bounds(Vector<2>& l, Vector<2>& u) const
  {
    l.setZero();
    u.setConstant(inf);
  }
  static constexpr double scale = 1.0 / (27.0 * std::numbers::sqrt3);
  bool evaluate_functions(const Vector<2>& x, double& f, Vector<0>&, Vector<3>& g)
  {
    f = scale * ((x(0) - 3.0) * (x(0) - 3.0) - 9.0) * std::pow(x(1), 3);
    g(0) = -(x(0) / std::numbers::sqrt3 - x(1));
    g(1) = -(x(0) + std::numbers::sqrt3 * x(1));
    g(2) = -(6.0 - x(0) - std::numbers::sqrt3 * x(1));
    return true;
  }
  bool evaluate_gradients(const Vector<2>& x, Vector<2>& gf, Matrix<0, 2>&, Matrix<3, 2>& dg)
  {
    gf(0) = scale * 2.0 * (x(0) - 3.0) * std::pow(x(1), 3);
    gf(1) = scale * 3.0 * ((x(0) - 3.0) * (x(0) - 3.0) - 9.0) * x(1) * x(1);
    const double r3 = std::numbers::sqrt3;
    dg << -1.0 / r3, 1.0, -1.0, -r3, 1.0, r3;
    return true;
  }
};

struct Hs027 {
  static constexpr const char* name = "HS027";
  static constexpr int num_variables = 3, num_equality = 1, num_inequality = 0;
  static Vector<3> start() { return vec<3>({2.0, 2.0, 2.0}); }
  static Vector<3> solution() { return vec<3>({-1.0, 1.0, 0.0}); }
  static constexpr double optimum = 0.04;
  void bounds(Vector<3>& l, Vector<3>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<1>& c, Vector<0>&)
  {
    f = 0.01 * (x(0) - 1.0) * (x(0) - 1.0) + (x(1) - x(0) * x(0)) * (x(1) - x(0) * x(0));
    c(0) = x(0) + x(2) * x(2) + 1.0;
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<1, 3>& dc, Matrix<0, 3>&)
  {
    gf(0) = 0.02 * (x(0) - 1.0) - 4.0 * x(0) * (x(1) - x(0) * x(0));
    gf(1) = 2.0 * (x(1) - x(0) * x(0));
    gf(2) = 0.0;
    dc << 1.0, 0.0, 2.0 * x(2);
    return true;
  }
};

struct Hs028 {
  static constexpr const char* name = "HS028";
  static constexpr int num_variables = 3, num_equality = 1, num_inequality = 0;
  static Vector<3> start() { return vec<3>({-4.0, 1.0, 1.0}); }
  static Vector<3> solution() { return vec<3>({0.5, -0.5, 0.5}); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<3>& l, Vector<3>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<1>& c, Vector<0>&)
  {
    f = (x(0) + x(1)) * (x(0) + x(1)) + (x(1) + x(2)) * (x(1) + x(2));
    c(0) = x(0) + 2.0 * x(1) + 3.0 * x(2) - 1.0;
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<1, 3>& dc, Matrix<0, 3>&)
  {
    gf = vec<3>({2.0 * (x(0) + x(1)), 2.0 * (x(0) + x(1)) + 2.0 * (x(1) + x(2)), 2.0 * (x(1) + x(2))});
    dc << 1.0, 2.0, 3.0;
    return true;
  }
};

struct Hs030 {
  static constexpr const char* name = "HS030";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 1;
  static Vector<3> start() { return vec<3>({1.0, 1.0, 1.0}); }
  static Vector<3> solution() { return vec<3>({1.0, 0.0, 0.0}); }
  static constexpr double optimum = 1.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l = vec<3>({1.0, -10.0, -10.0});
    u.setConstant(10.0);
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = x.squaredNorm();
    g(0) = -(x(0) * x(0) + x(1) * x(1) - 1.0);
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<1, 3>& dg)
  {
    gf = 2.0 * x;
    dg << -2.0 * x(0), -2.0 * x(1), 0.0;
    return true;
  }
};

struct Hs031 {
  static constexpr const char* name = "HS031";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 1;
  static Vector<3> start() { return vec<3>({1.0, 1.0, 1.0}); }
  static Vector<3> solution() { return vec<3>({1.0 / std::numbers::sqrt3, std::numbers::sqrt3, 0.0}); }
  static constexpr double optimum = 6.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l = vec<3>({-10.0, 1.0, -10.0});
    u = vec<3>({10.0, 10.0, 1.0});
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = 9.0 * x(0) * x(0) + x(1) * x(1) + 9.0 * x(2) * x(2);
    g(0) = -(x(0) * x(1) - 1.0);
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<1, 3>& dg)
  {
    gf = vec<3>({18.0 * x(0), 2.0 * x(1), 18.0 * x(2)});
    dg << -x(1), -x(0), 0.0;
    return true;
  }
};

struct Hs032 {
  static constexpr const char* name = "HS032";
  static constexpr int num_variables = 3, num_equality = 1, num_inequality = 1;
  static Vector<3> start() { return vec<3>({0.1, 0.7, 0.2}); }
  static Vector<3> solution() { return vec<3>({0.0, 0.0, 1.0}); }
  static constexpr double optimum = 1.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l.setZero();
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<1>& c, Vector<1>& g)
  {
    const double a = x(0) + 3.0 * x(1) + x(2);
    f = a * a + 4.0 * (x(0) - x(1)) * (x(0) - x(1));
    c(0) = 1.0 - x(0) - x(1) - x(2);
    g(0) = -(6.0 * x(1) + 4.0 * x(2) - std::pow(x(0), 3) - 3.0);
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<1, 3>& dc, Matrix<1, 3>& dg)
  {
    const double a = x(0) + 3.0 * x(1) + x(2);
    gf = vec<3>({2.0 * a + 8.0 * (x(0) - x(1)), 6.0 * a - 8.0 * (x(0) - x(1)), 2.0 * a});
    dc << -1.0, -1.0, -1.0;
    dg << 3.0 * x(0) * x(0), -6.0, -4.0;
    return true;
  }
};

struct Hs033 {
  static constexpr const char* name = "HS033";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 2;
  static Vector<3> start() { return vec<3>({0.0, 0.0, 3.0}); }
  static Vector<3> solution() { return vec<3>({0.0, std::numbers::sqrt2, std::numbers::sqrt2}); }
  static constexpr double optimum = std::numbers::sqrt2 - 6.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l.setZero();
    u = vec<3>({inf, inf, 5.0});
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = (x(0) - 1.0) * (x(0) - 2.0) * (x(0) - 3.0) + x(2);
    g(0) = -(x(2) * x(2) - x(1) * x(1) - x(0) * x(0));
    g(1) = -(x.squaredNorm() - 4.0);
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<2, 3>& dg)
  {
    gf(0) = (x(0) - 2.0) * (x(0) - 3.0) + (x(0) - 1.0) * (x(0) - 3.0) + (x(0) - 1.0) * (x(0) - 2.0);
    gf(1) = 0.0;
    gf(2) = 1.0;
    dg << 2.0 * x(0), 2.0 * x(1), -2.0 * x(2), -2.0 * x(0), -2.0 * x(1), -2.0 * x(2);
    return true;
  }
};

struct Hs034 {
  static constexpr const char* name = "HS034";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 2;
  static Vector<3> start() { return vec<3>({0.0, 1.05, 2.9}); }
  static Vector<3> solution() { return vec<3>({std::log(std::log(10.0)), std::log(10.0), 10.0}); }
  static constexpr double optimum = -0.834032445;  // -ln(ln 10)
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l.setZero();
    u = vec<3>({100.0, 100.0, 10.0});
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = -x(0);
    g(0) = std::exp(x(0)) - x(1);
    g(1) = std::exp(x(1)) - x(2);
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<2, 3>& dg)
  {
    gf = vec<3>({-1.0, 0.0, 0.0});
    dg << std::exp(x(0)), -1.0, 0.0, 0.0, std::exp(x(1)), -1.0;
    return true;
  }
};

struct Hs035 {
  static constexpr const char* name = "HS035";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 1;
  static Vector<3> start() { return vec<3>({0.5, 0.5, 0.5}); }
  static Vector<3> solution() { return vec<3>({4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0}); }
  static constexpr double optimum = 1.0 / 9.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l.setZero();
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = 9.0 - 8.0 * x(0) - 6.0 * x(1) - 4.0 * x(2) + 2.0 * x(0) * x(0) + 2.0 * x(1) * x(1) + x(2) * x(2) +
        2.0 * x(0) * x(1) + 2.0 * x(0) * x(2);
    g(0) = x(0) + x(1) + 2.0 * x(2) - 3.0;
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<1, 3>& dg)
  {
    gf = vec<3>({-8.0 + 4.0 * x(0) + 2.0 * x(1) + 2.0 * x(2), -6.0 + 4.0 * x(1) + 2.0 * x(0), -4.0 + 2.0 * x(2) + 2.0 * x(0)});
    dg << 1.0, 1.0, 2.0;
    return true;
  }
};

struct Hs036 {
  static constexpr const char* name = "HS036";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 1;
  static Vector<3> start() { return vec<3>({10.0, 10.0, 10.0}); }
  static Vector<3> solution() { return vec<3>({20.0, 11.0, 15.0}); }
  static constexpr double optimum = -3300.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l.setZero();
    u = vec<3>({20.0, 11.0, 42.0});
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<1>& g)
  {
    f = -x(0) * x(1) * x(2);
    g(0) = x(0) + 2.0 * x(1) + 2.0 * x(2) - 72.0;
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<1, 3>& dg)
  {
    gf = vec<3>({-x(1) * x(2), -x(0) * x(2), -x(0) * x(1)});
    dg << 1.0, 2.0, 2.0;
    return true;
  }
};

struct Hs037 {
  static constexpr const char* name = "HS037";
  static constexpr int num_variables = 3, num_equality = 0, num_inequality = 2;
  static Vector<3> start() { return vec<3>({10.0, 10.0, 10.0}); }
  static Vector<3> solution() { return vec<3>({24.0, 12.0, 12.0}); }
  static constexpr double optimum = -3456.0;
  void bounds(Vector<3>& l, Vector<3>& u) const
  {
    l.setZero();
    u.setConstant(42.0);
  }
  bool evaluate_functions(const Vector<3>& x, double& f, Vector<0>&, Vector<2>& g)
  {
    f = -x(0) * x(1) * x(2);
    g(0) = x(0) + 2.0 * x(1) + 2.0 * x(2) - 72.0;
    g(1) = -(x(0) + 2.0 * x(1) + 2.0 * x(2));
    return true;
  }
  bool evaluate_gradients(const Vector<3>& x, Vector<3>& gf, Matrix<0, 3>&, Matrix<2, 3>& dg)
  {
    gf = vec<3>({-x(1) * x(2), -x(0) * x(2), -x(0) * x(1)});
    dg << 1.0, 2.0, 2.0, -1.0, -2.0, -2.0;
    return true;
  }
};

// Colville's function.
struct Hs038 {
  static constexpr const char* name = "HS038";
  static constexpr int num_variables = 4, num_equality = 0, num_inequality = 0;
  static Vector<4> start() { return vec<4>({-3.0, -1.0, -3.0, -1.0}); }
  static Vector<4> solution() { return Vector<4>::Ones(); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<4>& l, Vector<4>& u) const
  {
    l.setConstant(-10.0);
    u.setConstant(10.0);
  }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = 100.0 * std::pow(x(1) - x(0) * x(0), 2) + std::pow(1.0 - x(0), 2) + 90.0 * std::pow(x(3) - x(2) * x(2), 2) +
        std::pow(1.0 - x(2), 2) + 10.1 * (std::pow(x(1) - 1.0, 2) + std::pow(x(3) - 1.0, 2)) +
        19.8 * (x(1) - 1.0) * (x(3) - 1.0);
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<0, 4>&, Matrix<0, 4>&)
  {
    gf(0) = -400.0 * x(0) * (x(1) - x(0) * x(0)) - 2.0 * (1.0 - x(0));
    gf(1) = 200.0 * (x(1) - x(0) * x(0)) + 20.2 * (x(1) - 1.0) + 19.8 * (x(3) - 1.0);
    gf(2) = -360.0 * x(2) * (x(3) - x(2) * x(2)) - 2.0 * (1.0 - x(2));
    gf(3) = 180.0 * (x(3) - x(2) * x(2)) + 20.2 * (x(3) - 1.0) + 19.8 * (x(1) - 1.0);
    return true;
  }
};

struct Hs039 {
  static constexpr const char* name = "HS039";
  static constexpr int num_variables = 4, num_equality = 2, num_inequality = 0;
  static Vector<4> start() { return vec<4>({2.0, 2.0, 2.0, 2.0}); }
  static Vector<4> solution() { return vec<4>({1.0, 1.0, 0.0, 0.0}); }
  static constexpr double optimum = -1.0;
  void bounds(Vector<4>& l, Vector<4>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<2>& c, Vector<0>&)
  {
    f = -x(0);
    c(0) = x(1) - std::pow(x(0), 3) - x(2) * x(2);
    c(1) = x(0) * x(0) - x(1) - x(3) * x(3);
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<2, 4>& dc, Matrix<0, 4>&)
  {
    gf = vec<4>({-1.0, 0.0, 0.0, 0.0});
    dc << -3.0 * x(0) * x(0), 1.0, -2.0 * x(2), 0.0, 2.0 * x(0), -1.0, 0.0, -2.0 * x(3);
    return true;
  }
};

struct Hs040 {
  static constexpr const char* name = "HS040";
  static constexpr int num_variables = 4, num_equality = 3, num_inequality = 0;
  static Vector<4> start() { return Vector<4>::Constant(0.8); }
  static Vector<4> solution() { return vec<4>({std::pow(2.0, -1.0 / 3.0), std::pow(2.0, -0.5), std::pow(2.0, -11.0 / 12.0), std::pow(2.0, -0.25)}); }
  static constexpr double optimum = -0.25;
  void bounds(Vector<4>& l, Vector<4>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<3>& c, Vector<0>&)
  {
    f = -x(0) * x(1) * x(2) * x(3);
    c(0) = std::pow(x(0), 3) + x(1) * x(1) - 1.0;
    c(1) = x(0) * x(0) * x(3) - x(2);
    c(2) = x(3) * x(3) - x(1);
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<3, 4>& dc, Matrix<0, 4>&)
  {
    gf = vec<4>({-x(1) * x(2) * x(3), -x(0) * x(2) * x(3), -x(0) * x(1) * x(3), -x(0) * x(1) * x(2)});
    dc << 3.0 * x(0) * x(0), 2.0 * x(1), 0.0, 0.0, 2.0 * x(0) * x(3), 0.0, -1.0, x(0) * x(0), 0.0, -1.0, 0.0, 2.0 * x(3);
    return true;
  }
};

struct Hs041 {
  static constexpr const char* name = "HS041";
  static constexpr int num_variables = 4, num_equality = 1, num_inequality = 0;
  static Vector<4> start() { return Vector<4>::Constant(2.0); }
  static Vector<4> solution() { return vec<4>({2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 2.0}); }
  static constexpr double optimum = 52.0 / 27.0;
  void bounds(Vector<4>& l, Vector<4>& u) const
  {
    l.setZero();
    u = vec<4>({1.0, 1.0, 1.0, 2.0});
  }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<1>& c, Vector<0>&)
  {
    f = 2.0 - x(0) * x(1) * x(2);
    c(0) = x(0) + 2.0 * x(1) + 2.0 * x(2) - x(3);
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<1, 4>& dc, Matrix<0, 4>&)
  {
    gf = vec<4>({-x(1) * x(2), -x(0) * x(2), -x(0) * x(1), 0.0});
    dc << 1.0, 2.0, 2.0, -1.0;
    return true;
  }
};

struct Hs042 {
  static constexpr const char* name = "HS042";
  static constexpr int num_variables = 4, num_equality = 2, num_inequality = 0;
  static Vector<4> start() { return Vector<4>::Ones(); }
  static Vector<4> solution() { return vec<4>({2.0, 2.0, 0.6 * std::numbers::sqrt2, 0.8 * std::numbers::sqrt2}); }
  static constexpr double optimum = 28.0 - 10.0 * std::numbers::sqrt2;
  void bounds(Vector<4>& l, Vector<4>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<2>& c, Vector<0>&)
  {
    f = 0.0;
    for (int i = 0; i < 4; ++i) {
      f += (x(i) - (i + 1.0)) * (x(i) - (i + 1.0));
    }
    c(0) = x(0) - 2.0;
    c(1) = x(2) * x(2) + x(3) * x(3) - 2.0;
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<2, 4>& dc, Matrix<0, 4>&)
  {
    for (int i = 0; i < 4; ++i) {
      gf(i) = 2.0 * (x(i) - (i + 1.0));
    }
    dc << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0 * x(2), 2.0 * x(3);
    return true;
  }
};

// Rosen-Suzuki.
struct Hs043 {
  static constexpr const char* name = "HS043";
  static constexpr int num_variables = 4, num_equality = 0, num_inequality = 3;
  static Vector<4> start() { return Vector<4>::Zero(); }
  static Vector<4> solution() { return vec<4>({0.0, 1.0, 2.0, -1.0}); }
  static constexpr double optimum = -44.0;
  void bounds(Vector<4>& l, Vector<4>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<0>&, Vector<3>& g)
  {
    f = x(0) * x(0) + x(1) * x(1) + 2.0 * x(2) * x(2) + x(3) * x(3) - 5.0 * x(0) - 5.0 * x(1) - 21.0 * x(2) + 7.0 * x(3);
    g(0) = -(8.0 - x.squaredNorm() - x(0) + x(1) - x(2) + x(3));
    g(1) = -(10.0 - x(0) * x(0) - 2.0 * x(1) * x(1) - x(2) * x(2) - 2.0 * x(3) * x(3) + x(0) + x(3));
    g(2) = -(5.0 - 2.0 * x(0) * x(0) - x(1) * x(1) - x(2) * x(2) - 2.0 * x(0) + x(1) + x(3));
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<0, 4>&, Matrix<3, 4>& dg)
  {
    gf = vec<4>({2.0 * x(0) - 5.0, 2.0 * x(1) - 5.0, 4.0 * x(2) - 21.0, 2.0 * x(3) + 7.0});
    dg << 2.0 * x(0) + 1.0, 2.0 * x(1) - 1.0, 2.0 * x(2) + 1.0, 2.0 * x(3) - 1.0,  //
        2.0 * x(0) - 1.0, 4.0 * x(1), 2.0 * x(2), 4.0 * x(3) - 1.0,                 //
        4.0 * x(0) + 2.0, 2.0 * x(1) - 1.0, 2.0 * x(2), -1.0;
    return true;
  }
};

struct Hs044 {
  static constexpr const char* name = "HS044";
  static constexpr int num_variables = 4, num_equality = 0, num_inequality = 6;
  static Vector<4> start() { return Vector<4>::Zero(); }
  static Vector<4> solution() { return vec<4>({0.0, 3.0, 0.0, 4.0}); }
  static constexpr double optimum = -15.0;
  void bounds(Vector<4>& l, Vector<4>& u) const
  {
    l.setZero();
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<0>&, Vector<6>& g)
  {
    f = x(0) - x(1) - x(2) - x(0) * x(2) + x(0) * x(3) + x(1) * x(2) - x(1) * x(3);
    g(0) = x(0) + 2.0 * x(1) - 8.0;
    g(1) = 4.0 * x(0) + x(1) - 12.0;
    g(2) = 3.0 * x(0) + 4.0 * x(1) - 12.0;
    g(3) = 2.0 * x(2) + x(3) - 8.0;
    g(4) = x(2) + 2.0 * x(3) - 8.0;
    g(5) = x(2) + x(3) - 5.0;
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<0, 4>&, Matrix<6, 4>& dg)
  {
    gf = vec<4>({1.0 - x(2) + x(3), -1.0 + x(2) - x(3), -1.0 - x(0) + x(1), x(0) - x(1)});
    dg << 1.0, 2.0, 0.0, 0.0, 4.0, 1.0, 0.0, 0.0, 3.0, 4.0, 0.0, 0.0, 0.0, 0.0, 2.0, 1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0,
        1.0, 1.0;
    return true;
  }
};

struct Hs045 {
  static constexpr const char* name = "HS045";
  static constexpr int num_variables = 5, num_equality = 0, num_inequality = 0;
  static Vector<5> start() { return Vector<5>::Constant(2.0); }
  static Vector<5> solution() { return vec<5>({1.0, 2.0, 3.0, 4.0, 5.0}); }
  static constexpr double optimum = 1.0;
  void bounds(Vector<5>& l, Vector<5>& u) const
  {
    l.setZero();
    u = vec<5>({1.0, 2.0, 3.0, 4.0, 5.0});
  }
  bool evaluate_functions(const Vector<5>& x, double& f, Vector<0>&, Vector<0>&)
  {
    f = 2.0 - x.prod() / 120.0;
    return true;
  }
  bool evaluate_gradients(const Vector<5>& x, Vector<5>& gf, Matrix<0, 5>&, Matrix<0, 5>&)
  {
    for (int i = 0; i < 5; ++i) {
      double p = 1.0;
      for (int j = 0; j < 5; ++j) {
        p *= j == i ? 1.0 : x(j);
      }
      gf(i) = -p / 120.0;
    }
    return true;
  }
};

struct Hs048 {
  static constexpr const char* name = "HS048";
  static constexpr int num_variables = 5, num_equality = 2, num_inequality = 0;
  static Vector<5> start() { return vec<5>({3.0, 5.0, -3.0, 2.0, -2.0}); }
  static Vector<5> solution() { return Vector<5>::Ones(); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<5>& l, Vector<5>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<5>& x, double& f, Vector<2>& c, Vector<0>&)
  {
    f = (x(0) - 1.0) * (x(0) - 1.0) + (x(1) - x(2)) * (x(1) - x(2)) + (x(3) - x(4)) * (x(3) - x(4));
    c(0) = x.sum() - 5.0;
    c(1) = x(2) - 2.0 * (x(3) + x(4)) + 3.0;
    return true;
  }
  bool evaluate_gradients(const Vector<5>& x, Vector<5>& gf, Matrix<2, 5>& dc, Matrix<0, 5>&)
  {
    gf = vec<5>({2.0 * (x(0) - 1.0), 2.0 * (x(1) - x(2)), -2.0 * (x(1) - x(2)), 2.0 * (x(3) - x(4)), -2.0 * (x(3) - x(4))});
    dc << 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, -2.0, -2.0;
    return true;
  }
};

struct Hs051 {
  static constexpr const char* name = "HS051";
  static constexpr int num_variables = 5, num_equality = 3, num_inequality = 0;
  static Vector<5> start() { return vec<5>({2.5, 0.5, 2.0, -1.0, 0.5}); }
  static Vector<5> solution() { return Vector<5>::Ones(); }
  static constexpr double optimum = 0.0;
  void bounds(Vector<5>& l, Vector<5>& u) const { unbounded(l, u); }
  bool evaluate_functions(const Vector<5>& x, double& f, Vector<3>& c, Vector<0>&)
  {
    f = (x(0) - x(1)) * (x(0) - x(1)) + (x(1) + x(2) - 2.0) * (x(1) + x(2) - 2.0) + (x(3) - 1.0) * (x(3) - 1.0) +
        (x(4) - 1.0) * (x(4) - 1.0);
    c(0) = x(0) + 3.0 * x(1) - 4.0;
    c(1) = x(2) + x(3) - 2.0 * x(4);
    c(2) = x(1) - x(4);
    return true;
  }
  bool evaluate_gradients(const Vector<5>& x, Vector<5>& gf, Matrix<3, 5>& dc, Matrix<0, 5>&)
  {
    const double a = x(1) + x(2) - 2.0;
    gf = vec<5>({2.0 * (x(0) - x(1)), -2.0 * (x(0) - x(1)) + 2.0 * a, 2.0 * a, 2.0 * (x(3) - 1.0), 2.0 * (x(4) - 1.0)});
    dc << 1.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, -2.0, 0.0, 1.0, 0.0, 0.0, -1.0;
    return true;
  }
};

struct Hs071 {
  static constexpr const char* name = "HS071";
  static constexpr int num_variables = 4, num_equality = 1, num_inequality = 1;
  static Vector<4> start() { return vec<4>({1.0, 5.0, 5.0, 1.0}); }
  static Vector<4> solution() { return vec<4>({1.0, 4.7429994, 3.8211503, 1.3794082}); }
  static constexpr double optimum = 17.0140173;
  void bounds(Vector<4>& l, Vector<4>& u) const
  {
    l.setConstant(1.0);
    u.setConstant(5.0);
  }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<1>& c, Vector<1>& g)
  {
    f = x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
    c(0) = x.squaredNorm() - 40.0;
    g(0) = 25.0 - x.prod();
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<1, 4>& dc, Matrix<1, 4>& dg)
  {
    gf(0) = x(3) * (2.0 * x(0) + x(1) + x(2));
    gf(1) = x(0) * x(3);
    gf(2) = x(0) * x(3) + 1.0;
    gf(3) = x(0) * (x(0) + x(1) + x(2));
    dc = 2.0 * x.transpose();
    dg << -x(1) * x(2) * x(3), -x(0) * x(2) * x(3), -x(0) * x(1) * x(3), -x(0) * x(1) * x(2);
    return true;
  }
};

struct Hs076 {
  static constexpr const char* name = "HS076";
  static constexpr int num_variables = 4, num_equality = 0, num_inequality = 3;
  static Vector<4> start() { return Vector<4>::Constant(0.5); }
  static Vector<4> solution() { return vec<4>({3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0}); }
  static constexpr double optimum = -103.0 / 22.0;  // -4.6818181...
  void bounds(Vector<4>& l, Vector<4>& u) const
  {
    l.setZero();
    u.setConstant(inf);
  }
  bool evaluate_functions(const Vector<4>& x, double& f, Vector<0>&, Vector<3>& g)
  {
    f = x(0) * x(0) + 0.5 * x(1) * x(1) + x(2) * x(2) + 0.5 * x(3) * x(3) - x(0) * x(2) + x(2) * x(3) - x(0) - 3.0 * x(1) +
        x(2) - x(3);
    g(0) = x(0) + 2.0 * x(1) + x(2) + x(3) - 5.0;
    g(1) = 3.0 * x(0) + x(1) + 2.0 * x(2) - x(3) - 4.0;
    g(2) = -(x(1) + 4.0 * x(2) - 1.5);
    return true;
  }
  bool evaluate_gradients(const Vector<4>& x, Vector<4>& gf, Matrix<0, 4>&, Matrix<3, 4>& dg)
  {
    gf = vec<4>({2.0 * x(0) - x(2) - 1.0, x(1) - 3.0, 2.0 * x(2) - x(0) + x(3) + 1.0, x(3) + x(2) - 1.0});
    dg << 1.0, 2.0, 1.0, 1.0, 3.0, 1.0, 2.0, -1.0, 0.0, -1.0, -4.0, 0.0;
    return true;
  }
};

// 15 variables, 29 linear inequalities (ramp limits and demands), separable quadratic cost.
struct Hs118 {
  static constexpr const char* name = "HS118";
  static constexpr int num_variables = 15, num_equality = 0, num_inequality = 29;
  static Vector<15> start()
  {
    return vec<15>({20.0, 55.0, 15.0, 20.0, 60.0, 20.0, 20.0, 60.0, 20.0, 20.0, 60.0, 20.0, 20.0, 60.0, 20.0});
  }
  static Vector<15> solution()
  {
    return vec<15>({8.0, 49.0, 3.0, 1.0, 56.0, 0.0, 1.0, 63.0, 6.0, 3.0, 70.0, 12.0, 5.0, 77.0, 18.0});
  }
  static constexpr double optimum = 664.8204500;
  void bounds(Vector<15>& l, Vector<15>& u) const
  {
    l.setZero();
    l(0) = 8.0;
    l(1) = 43.0;
    l(2) = 3.0;
    u(0) = 21.0;
    u(1) = 57.0;
    u(2) = 16.0;
    for (int k = 1; k <= 4; ++k) {
      u(3 * k) = 90.0;
      u(3 * k + 1) = 120.0;
      u(3 * k + 2) = 60.0;
    }
  }
  static constexpr double linear[3] = {2.3, 1.7, 2.2};
  static constexpr double quadratic[3] = {0.0001, 0.0001, 0.00015};
  static constexpr double ramp_up[3] = {6.0, 7.0, 6.0};    // x_{k+1} - x_k <= ramp_up
  static constexpr double demand[5] = {60.0, 50.0, 70.0, 85.0, 100.0};
  bool evaluate_functions(const Vector<15>& x, double& f, Vector<0>&, Vector<29>& g)
  {
    f = 0.0;
    for (int i = 0; i < 15; ++i) {
      f += linear[i % 3] * x(i) + quadratic[i % 3] * x(i) * x(i);
    }
    int r = 0;
    for (int j = 1; j <= 4; ++j) {
      for (int m = 0; m < 3; ++m) {
        const double step = x(3 * j + m) - x(3 * (j - 1) + m);
        g(r++) = step - ramp_up[m];  // step + 7 <= 13 (or 14)
        g(r++) = -(step + 7.0);      // step + 7 >= 0
      }
    }
    for (int k = 0; k < 5; ++k) {
      g(r++) = demand[k] - (x(3 * k) + x(3 * k + 1) + x(3 * k + 2));
    }
    return true;
  }
  bool evaluate_gradients(const Vector<15>& x, Vector<15>& gf, Matrix<0, 15>&, Matrix<29, 15>& dg)
  {
    for (int i = 0; i < 15; ++i) {
      gf(i) = linear[i % 3] + 2.0 * quadratic[i % 3] * x(i);
    }
    dg.setZero();
    int r = 0;
    for (int j = 1; j <= 4; ++j) {
      for (int m = 0; m < 3; ++m) {
        dg(r, 3 * j + m) = 1.0;
        dg(r, 3 * (j - 1) + m) = -1.0;
        ++r;
        dg(r, 3 * j + m) = -1.0;
        dg(r, 3 * (j - 1) + m) = 1.0;
        ++r;
      }
    }
    for (int k = 0; k < 5; ++k) {
      dg(r, 3 * k) = dg(r, 3 * k + 1) = dg(r, 3 * k + 2) = -1.0;
      ++r;
    }
    return true;
  }
};

}  // namespace pkc::test::hs
