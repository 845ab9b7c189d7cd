// The expression graph of the CMTM code generator (docs/theory.md §12): a scalar type, Expr, whose arithmetic records
// a node in a graph instead of computing, so that the generator can run the CMTM passes once on a model with
// symbolic joint coordinates and write the straight-line C code of the result (expression_graph.cpp: emitFunction).
//
// The model's constants fold while the graph is built: constant operands are combined at once, x + 0, x * 1,
// x * 0, x - x and double negations vanish, and a node identical to an existing one is that node (hash-consing), so
// that the common subexpressions of the passes are computed once. Zero entries of an axis, an offset or an inertia
// therefore cost nothing in the generated code. x * 0 = 0 holds for the finite values the passes see (validateState
// refuses non-finite states before any generated function runs).
//
// Private to the generator: Expr works only inside a GraphScope, which makes one graph current for its thread.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace cmtm::codegen {

// Less is 1 when a < b, else 0; Select is b when a != 0, else c (both branches are computed: the unselected one may
// be NaN, as a closed form at its singular point is, and is never read).
enum class Op : std::uint8_t { Constant, Input, Add, Sub, Mul, Div, Neg, Sin, Cos, Sqrt, Less, Select };

struct Node {
  Op op = Op::Constant;
  int a = -1, b = -1, c = -1;  // operands (node ids), -1 when unused
  double value = 0;    // Constant: its value
  int input = -1;      // Input: its index in the function's input list
};

class Graph {
 public:
  Graph();  // node 0 is the constant 0, node 1 the constant 1
  int constant(double value);
  int input(int index);
  int unary(Op op, int a);
  int binary(Op op, int a, int b);
  int select(int condition, int if_true, int if_false);
  const Node& node(int id) const { return nodes_[static_cast<size_t>(id)]; }
  int size() const { return static_cast<int>(nodes_.size()); }
  bool isConstant(int id) const { return node(id).op == Op::Constant; }
  bool isConstant(int id, double v) const { return isConstant(id) && node(id).value == v; }

 private:
  int intern(const Node& n);
  struct Key {
    Op op;
    int a, b, c, input;
    std::uint64_t bits;  // the constant's bit pattern
    bool operator==(const Key& o) const {
      return op == o.op && a == o.a && b == o.b && c == o.c && input == o.input && bits == o.bits;
    }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  std::vector<Node> nodes_;
  std::unordered_map<Key, int, KeyHash> memo_;
};

// The graph Expr records into on this thread, for the lifetime of the scope (scopes do not nest).
class GraphScope {
 public:
  explicit GraphScope(Graph& graph);
  ~GraphScope();
  GraphScope(const GraphScope&) = delete;
  GraphScope& operator=(const GraphScope&) = delete;
};
Graph& currentGraph();  // throws cmtm::Error outside a GraphScope

// A scalar of the graph: a node id. Default-constructed and double-constructed values are constants.
class Expr {
 public:
  Expr() : id(0) {}
  Expr(double v);  // NOLINT: implicit, so that Eigen and the spatial templates can write S(0), S(mass)
  Expr(int v) : Expr(static_cast<double>(v)) {}
  static Expr fromId(int id) {
    Expr e;
    e.id = id;
    return e;
  }
  static Expr input(int index);
  bool isConstant(double v) const { return currentGraph().isConstant(id, v); }
  Expr& operator+=(const Expr& o);
  Expr& operator-=(const Expr& o);
  Expr& operator*=(const Expr& o);
  Expr& operator/=(const Expr& o);
  int id;
};

Expr operator+(const Expr& a, const Expr& b);
Expr operator-(const Expr& a, const Expr& b);
Expr operator*(const Expr& a, const Expr& b);
Expr operator/(const Expr& a, const Expr& b);
Expr operator-(const Expr& a);
Expr sin(const Expr& a);
Expr cos(const Expr& a);
Expr sqrt(const Expr& a);
// a < b ? if_true : if_false, both branches computed (Op::Select).
Expr selectLess(const Expr& a, const Expr& b, const Expr& if_true, const Expr& if_false);
// d e / d (input `index`), by the chain rule over the graph (forward mode, new nodes in the same graph); a Select
// differentiates its chosen branch, a Less is piecewise constant.
Expr derivative(const Expr& e, int index);
int inputIndex(const Expr& e);  // the input index of an Expr::input, throws cmtm::Error for any other node

// One array argument of a generated function: its C name and length.
struct Argument {
  std::string name;
  int size = 0;
};

// The operations of one part of a generated function. gcc -O3's time grows faster than linearly with the length of
// a straight-line function (Talos' gradient of 1/2 |tau|^2, 20743 operations: 27-28 s as one function, 3.3 s in parts
// of 1000; a prototype split at 250-5000 took 3.4-5.7 s), and the parts ran faster too (0.85-0.92x the time of one
// function: the compiler schedules and allocates registers better in short ones).
constexpr int kPartOperations = 1000;
// Up to this many operations a function stays whole: it compiles in about a second either way, and its parts would
// only add calls and stores (ur5's row, 1392 operations: 1.025x the time in two parts).
constexpr int kOneFunctionOperations = 2000;

// The C definition of `double name(const double* in..., double* out...)` (or void when `returns` is empty)
// computing `outputs` from the inputs: one `const double tK = ...;` per reachable node in creation order (which is
// deterministic: same passes, same bytes), constants written with 17 significant digits. Input node k reads element
// k of the concatenated inputs. `returns`, when given, is a scalar returned by the function. Past
// kOneFunctionOperations operations the body is cut, in that order, into parts of kPartOperations: static functions
// (not inlined) called in turn, each writing the outputs it computes, with the values a later part reads passed
// through a stack array w. The operations and their order are the same either way, so the results are bitwise the
// same.
std::string emitFunction(const Graph& graph, const std::string& name, const std::vector<Argument>& inputs,
                         const std::vector<Argument>& outputs, const std::vector<std::vector<Expr>>& output_values,
                         const Expr* returns = nullptr);

// Nodes a set of outputs needs (reachable operations, constants and inputs excluded): the generated code's size.
int countOperations(const Graph& graph, const std::vector<std::vector<Expr>>& output_values);

}  // namespace cmtm::codegen

namespace Eigen {
template <>
struct NumTraits<cmtm::codegen::Expr> : NumTraits<double> {
  using Real = cmtm::codegen::Expr;
  using NonInteger = cmtm::codegen::Expr;
  using Nested = cmtm::codegen::Expr;
  using Literal = cmtm::codegen::Expr;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 1, AddCost = 1, MulCost = 1 };
};
}  // namespace Eigen
