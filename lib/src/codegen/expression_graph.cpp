#include "codegen/expression_graph.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "cmtm/core/error.hpp"

namespace cmtm::codegen {
namespace {

thread_local Graph* current_graph = nullptr;

std::uint64_t bitsOf(double v) {
  if (v == 0) v = 0;  // -0 and +0 are one constant
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

size_t Graph::KeyHash::operator()(const Key& k) const {
  std::uint64_t h = static_cast<std::uint64_t>(k.op) * 0x9E3779B97F4A7C15ull;
  for (std::uint64_t x : {static_cast<std::uint64_t>(k.a), static_cast<std::uint64_t>(k.b),
                          static_cast<std::uint64_t>(k.c), static_cast<std::uint64_t>(k.input), k.bits})
    h = (h ^ x) * 0x100000001B3ull + (h >> 29);
  return static_cast<size_t>(h);
}

Graph::Graph() {
  constant(0);
  constant(1);
}

int Graph::intern(const Node& n) {
  const Key key{n.op, n.a, n.b, n.c, n.input, n.op == Op::Constant ? bitsOf(n.value) : 0};
  const auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  nodes_.push_back(n);
  Node& stored = nodes_.back();
  if (stored.op == Op::Constant && stored.value == 0) stored.value = 0;
  const int id = static_cast<int>(nodes_.size()) - 1;
  memo_.emplace(key, id);
  return id;
}

int Graph::constant(double value) {
  Node n;
  n.op = Op::Constant;
  n.value = value;
  return intern(n);
}

int Graph::input(int index) {
  Node n;
  n.op = Op::Input;
  n.input = index;
  return intern(n);
}

int Graph::unary(Op op, int a) {
  const Node& x = node(a);
  if (x.op == Op::Constant) {
    switch (op) {
      case Op::Neg: return constant(-x.value);
      // Folded with this machine's libm: the joint coordinates are inputs, so no model constant goes through these.
      case Op::Sin: return constant(std::sin(x.value));
      case Op::Cos: return constant(std::cos(x.value));
      case Op::Sqrt: return constant(std::sqrt(x.value));
      default: break;
    }
  }
  if (op == Op::Neg && x.op == Op::Neg) return x.a;
  Node n;
  n.op = op;
  n.a = a;
  return intern(n);
}

int Graph::binary(Op op, int a, int b) {
  const Node &x = node(a), &y = node(b);
  const bool cx = x.op == Op::Constant, cy = y.op == Op::Constant;
  if (cx && cy) {
    switch (op) {
      case Op::Add: return constant(x.value + y.value);
      case Op::Sub: return constant(x.value - y.value);
      case Op::Mul: return constant(x.value * y.value);
      case Op::Div: return constant(x.value / y.value);
      case Op::Less: return constant(x.value < y.value ? 1.0 : 0.0);
      default: break;
    }
  }
  switch (op) {
    case Op::Add:
      if (cx && x.value == 0) return b;
      if (cy && y.value == 0) return a;
      if (y.op == Op::Neg) return binary(Op::Sub, a, y.a);
      if (x.op == Op::Neg) return binary(Op::Sub, b, x.a);
      if (a > b) std::swap(a, b);
      break;
    case Op::Sub:
      if (cy && y.value == 0) return a;
      if (cx && x.value == 0) return unary(Op::Neg, b);
      if (a == b) return 0;
      if (y.op == Op::Neg) return binary(Op::Add, a, y.a);
      if (x.op == Op::Neg) return unary(Op::Neg, binary(Op::Add, x.a, b));
      break;
    case Op::Mul:
      if ((cx && x.value == 0) || (cy && y.value == 0)) return 0;
      if (cx && x.value == 1) return b;
      if (cy && y.value == 1) return a;
      if (cx && x.value == -1) return unary(Op::Neg, b);
      if (cy && y.value == -1) return unary(Op::Neg, a);
      if (x.op == Op::Neg && y.op == Op::Neg) return binary(Op::Mul, x.a, y.a);
      if (x.op == Op::Neg) return unary(Op::Neg, binary(Op::Mul, x.a, b));
      if (y.op == Op::Neg) return unary(Op::Neg, binary(Op::Mul, a, y.a));
      if (cx && x.value < 0) return unary(Op::Neg, binary(Op::Mul, constant(-x.value), b));
      if (cy && y.value < 0) return unary(Op::Neg, binary(Op::Mul, a, constant(-y.value)));
      // c1 (c2 x) = (c1 c2) x: the passes' factors 2 and 1/2 (2 M z, then S^T G2 / 2) meet this way.
      if (cy) std::swap(a, b);
      if (isConstant(a) && node(b).op == Op::Mul && isConstant(node(b).a))
        return binary(Op::Mul, constant(node(a).value * node(node(b).a).value), node(b).b);
      if (isConstant(a) && node(b).op == Op::Mul && isConstant(node(b).b))
        return binary(Op::Mul, constant(node(a).value * node(node(b).b).value), node(b).a);
      if (a > b) std::swap(a, b);
      break;
    case Op::Div:
      if (cy && y.value == 1) return a;
      if (cx && x.value == 0) return 0;
      if (cy) return binary(Op::Mul, a, constant(1.0 / y.value));
      break;
    default: break;
  }
  Node n;
  n.op = op;
  n.a = a;
  n.b = b;
  return intern(n);
}

int Graph::select(int condition, int if_true, int if_false) {
  if (isConstant(condition)) return node(condition).value != 0 ? if_true : if_false;
  if (if_true == if_false) return if_true;
  Node n;
  n.op = Op::Select;
  n.a = condition;
  n.b = if_true;
  n.c = if_false;
  return intern(n);
}

GraphScope::GraphScope(Graph& graph) {
  if (current_graph) throw Error("codegen: nested graph scopes");
  current_graph = &graph;
}
GraphScope::~GraphScope() { current_graph = nullptr; }

Graph& currentGraph() {
  if (!current_graph) throw Error("codegen: an expression outside a graph scope");
  return *current_graph;
}

Expr::Expr(double v) : id(currentGraph().constant(v)) {}
Expr Expr::input(int index) { return fromId(currentGraph().input(index)); }
Expr& Expr::operator+=(const Expr& o) { return *this = *this + o; }
Expr& Expr::operator-=(const Expr& o) { return *this = *this - o; }
Expr& Expr::operator*=(const Expr& o) { return *this = *this * o; }
Expr& Expr::operator/=(const Expr& o) { return *this = *this / o; }

Expr operator+(const Expr& a, const Expr& b) { return Expr::fromId(currentGraph().binary(Op::Add, a.id, b.id)); }
Expr operator-(const Expr& a, const Expr& b) { return Expr::fromId(currentGraph().binary(Op::Sub, a.id, b.id)); }
Expr operator*(const Expr& a, const Expr& b) { return Expr::fromId(currentGraph().binary(Op::Mul, a.id, b.id)); }
Expr operator/(const Expr& a, const Expr& b) { return Expr::fromId(currentGraph().binary(Op::Div, a.id, b.id)); }
Expr operator-(const Expr& a) { return Expr::fromId(currentGraph().unary(Op::Neg, a.id)); }
Expr sin(const Expr& a) { return Expr::fromId(currentGraph().unary(Op::Sin, a.id)); }
Expr cos(const Expr& a) { return Expr::fromId(currentGraph().unary(Op::Cos, a.id)); }
Expr sqrt(const Expr& a) { return Expr::fromId(currentGraph().unary(Op::Sqrt, a.id)); }
Expr selectLess(const Expr& a, const Expr& b, const Expr& if_true, const Expr& if_false) {
  Graph& g = currentGraph();
  return Expr::fromId(g.select(g.binary(Op::Less, a.id, b.id), if_true.id, if_false.id));
}

namespace {

// The derivative of node `id`, memoized per call (the passes' expressions share subexpressions heavily).
Expr derivativeOf(int id, int index, std::unordered_map<int, int>& memo) {
  const auto it = memo.find(id);
  if (it != memo.end()) return Expr::fromId(it->second);
  const Node n = currentGraph().node(id);  // a copy: new nodes may reallocate the graph
  const Expr a = Expr::fromId(n.a), b = Expr::fromId(n.b), x = Expr::fromId(id);
  const auto d = [&](int operand) { return derivativeOf(operand, index, memo); };
  Expr r(0);
  switch (n.op) {
    case Op::Constant:
    case Op::Less: break;
    case Op::Input: r = Expr(n.input == index ? 1.0 : 0.0); break;
    case Op::Add: r = d(n.a) + d(n.b); break;
    case Op::Sub: r = d(n.a) - d(n.b); break;
    case Op::Mul: r = d(n.a) * b + a * d(n.b); break;
    case Op::Div: r = (d(n.a) - x * d(n.b)) / b; break;
    case Op::Neg: r = -d(n.a); break;
    case Op::Sin: r = cos(a) * d(n.a); break;
    case Op::Cos: r = -(sin(a) * d(n.a)); break;
    case Op::Sqrt: {
      const Expr da = d(n.a);
      r = da.isConstant(0) ? Expr(0) : da / (Expr(2) * x);
      break;
    }
    case Op::Select: r = Expr::fromId(currentGraph().select(n.a, d(n.b).id, d(n.c).id)); break;
  }
  memo.emplace(id, r.id);
  return r;
}

}  // namespace

int inputIndex(const Expr& e) {
  const Node& n = currentGraph().node(e.id);
  if (n.op != Op::Input) throw Error("codegen: not an input node");
  return n.input;
}

Expr derivative(const Expr& e, int index) {
  std::unordered_map<int, int> memo;
  return derivativeOf(e.id, index, memo);
}

namespace {

// The reachable operation nodes of the outputs, as flags over the graph.
std::vector<char> reachable(const Graph& g, const std::vector<std::vector<Expr>>& outputs, const Expr* returns) {
  std::vector<char> used(static_cast<size_t>(g.size()), 0);
  for (const auto& out : outputs)
    for (const Expr& e : out) used[static_cast<size_t>(e.id)] = 1;
  if (returns) used[static_cast<size_t>(returns->id)] = 1;
  for (int id = g.size() - 1; id >= 0; --id) {
    if (!used[static_cast<size_t>(id)]) continue;
    const Node& n = g.node(id);
    for (int operand : {n.a, n.b, n.c})
      if (operand >= 0) used[static_cast<size_t>(operand)] = 1;
  }
  return used;
}

std::string literal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eni") == std::string::npos) s += ".0";
  return v < 0 ? "(" + s + ")" : s;
}

}  // namespace

int countOperations(const Graph& graph, const std::vector<std::vector<Expr>>& output_values) {
  const std::vector<char> used = reachable(graph, output_values, nullptr);
  int n = 0;
  for (int id = 0; id < graph.size(); ++id)
    if (used[static_cast<size_t>(id)] && graph.node(id).op != Op::Constant && graph.node(id).op != Op::Input) ++n;
  return n;
}

std::string emitFunction(const Graph& g, const std::string& name, const std::vector<Argument>& inputs,
                         const std::vector<Argument>& outputs, const std::vector<std::vector<Expr>>& output_values,
                         const Expr* returns) {
  if (output_values.size() != outputs.size()) throw Error("codegen: " + name + ": outputs and their values differ");
  for (size_t k = 0; k < outputs.size(); ++k)
    if (static_cast<int>(output_values[k].size()) != outputs[k].size)
      throw Error("codegen: " + name + ": output " + outputs[k].name + " has the wrong size");
  // Where input k lives: argument name and element.
  std::vector<std::string> input_ref;
  for (const Argument& a : inputs)
    for (int k = 0; k < a.size; ++k) input_ref.push_back(a.name + "[" + std::to_string(k) + "]");
  const std::vector<char> used = reachable(g, output_values, returns);
  // The operations in creation order, numbered (tK); past kOneFunctionOperations, cut into parts of kPartOperations.
  const size_t nodes = static_cast<size_t>(g.size());
  std::vector<int> temp(nodes, -1), slot(nodes, -1);
  int operations = 0;
  for (int id = 0; id < g.size(); ++id) {
    const Node& n = g.node(id);
    if (used[static_cast<size_t>(id)] && n.op != Op::Constant && n.op != Op::Input)
      temp[static_cast<size_t>(id)] = operations++;
  }
  const int parts = operations <= kOneFunctionOperations ? 1 : (operations + kPartOperations - 1) / kPartOperations;
  const auto partOf = [&](int id) { return parts == 1 ? 0 : temp[static_cast<size_t>(id)] / kPartOperations; };
  // A value read by a later part (or returned, with parts) crosses through w[slot].
  int slots = 0;
  const auto cross = [&](int id) {
    if (slot[static_cast<size_t>(id)] < 0) slot[static_cast<size_t>(id)] = slots++;
  };
  if (parts > 1) {
    for (int id = 0; id < g.size(); ++id) {
      if (temp[static_cast<size_t>(id)] < 0) continue;
      const Node& n = g.node(id);
      for (int operand : {n.a, n.b, n.c})
        if (operand >= 0 && temp[static_cast<size_t>(operand)] >= 0 && partOf(operand) != partOf(id)) cross(operand);
    }
    if (returns && temp[static_cast<size_t>(returns->id)] >= 0) cross(returns->id);
  }
  // A node as read in part `in` (-1: the entry function).
  const auto ref = [&](int id, int in) -> std::string {
    const Node& n = g.node(id);
    if (n.op == Op::Constant) return literal(n.value);
    if (n.op == Op::Input) {
      if (n.input < 0 || n.input >= static_cast<int>(input_ref.size()))
        throw Error("codegen: " + name + ": input " + std::to_string(n.input) + " out of range");
      return input_ref[static_cast<size_t>(n.input)];
    }
    const size_t u = static_cast<size_t>(id);
    if (partOf(id) != in) return "w[" + std::to_string(slot[u]) + "]";
    return "t" + std::to_string(temp[u]);
  };
  std::string params;
  for (const Argument& a : inputs) params += (params.empty() ? "" : ", ") + std::string("const double* restrict ") + a.name;
  for (const Argument& a : outputs) params += (params.empty() ? "" : ", ") + std::string("double* restrict ") + a.name;
  // The statements of part p: its operations, the crossing values it defines, the outputs it computes.
  const auto body = [&](int p) {
    std::string s;
    for (int id = 0; id < g.size(); ++id) {
      const size_t u = static_cast<size_t>(id);
      if (temp[u] < 0 || partOf(id) != p) continue;
      const Node& n = g.node(id);
      std::string rhs;
      switch (n.op) {
        case Op::Add: rhs = ref(n.a, p) + " + " + ref(n.b, p); break;
        case Op::Sub: rhs = ref(n.a, p) + " - " + ref(n.b, p); break;
        case Op::Mul: rhs = ref(n.a, p) + " * " + ref(n.b, p); break;
        case Op::Div: rhs = ref(n.a, p) + " / " + ref(n.b, p); break;
        case Op::Neg: rhs = "-" + ref(n.a, p); break;
        case Op::Sin: rhs = "sin(" + ref(n.a, p) + ")"; break;
        case Op::Cos: rhs = "cos(" + ref(n.a, p) + ")"; break;
        case Op::Sqrt: rhs = "sqrt(" + ref(n.a, p) + ")"; break;
        case Op::Less: rhs = ref(n.a, p) + " < " + ref(n.b, p) + " ? 1.0 : 0.0"; break;
        case Op::Select: rhs = ref(n.a, p) + " != 0.0 ? " + ref(n.b, p) + " : " + ref(n.c, p); break;
        default: break;
      }
      s += "  const double " + ref(id, p) + " = " + rhs + ";\n";
      if (slot[u] >= 0) s += "  w[" + std::to_string(slot[u]) + "] = " + ref(id, p) + ";\n";
    }
    // Outputs: in the part that computes them; constants and inputs in the last part.
    for (size_t k = 0; k < outputs.size(); ++k)
      for (int i = 0; i < outputs[k].size; ++i) {
        const int id = output_values[k][static_cast<size_t>(i)].id;
        const int home = temp[static_cast<size_t>(id)] >= 0 ? partOf(id) : parts - 1;
        if (home == p) s += "  " + outputs[k].name + "[" + std::to_string(i) + "] = " + ref(id, p) + ";\n";
      }
    return s;
  };
  std::string s;
  if (parts == 1) {
    s = std::string(returns ? "double " : "void ") + name + "(" + params + ") {\n" + body(0);
    if (returns) s += "  return " + ref(returns->id, 0) + ";\n";
    return s + "}\n";
  }
  // Parts: functions the compiler must not inline (gcc inlines a static function called once, which would undo the
  // split), called in order by the entry function with the array of crossing values.
  s = "#if defined(__GNUC__)\n#define CMTM_GEN_PART static __attribute__((noinline)) void\n#else\n"
      "#define CMTM_GEN_PART static void\n#endif\n";
  for (int p = 0; p < parts; ++p)
    s += "CMTM_GEN_PART " + name + "_part" + std::to_string(p) + "(" + params + ", double* restrict w) {\n" + body(p) +
         "}\n";
  std::string args;
  for (const Argument& a : inputs) args += (args.empty() ? "" : ", ") + a.name;
  for (const Argument& a : outputs) args += (args.empty() ? "" : ", ") + a.name;
  s += std::string(returns ? "double " : "void ") + name + "(" + params + ") {\n  double w[" +
       std::to_string(std::max(1, slots)) + "];\n";
  for (int p = 0; p < parts; ++p) s += "  " + name + "_part" + std::to_string(p) + "(" + args + ", w);\n";
  if (returns) s += "  return " + ref(returns->id, -1) + ";\n";
  return s + "}\n";
}

}  // namespace cmtm::codegen
