"""Inlining: the body of a block's method written into the generated sub-step, instead of a call.

The simulator's sub-step calls about thirty small block methods (each dynamic block's
``derivatives`` four times for RK4, the witnesses, ``update_mode``, every ``output``). In CPython a
call costs about as much as the arithmetic of such a method, so :class:`Inliner` copies a method's
body into the generated code when that can be done without changing what it computes:

* the method is a plain ``def`` whose source file still holds the code that was imported (the
  recompiled source must give the same bytecode), with no decorator, closure or ``super()``, and
  only positional parameters;
* its body uses none of: loops, comprehensions, ``lambda``, nested ``def`` or ``class``, ``try``,
  ``with``, ``global``/``nonlocal``, ``import``, ``del``, ``yield``/``await``, assignment
  expressions or annotated assignments.

Then the parameters become the caller's arguments (a fresh local when the body assigns to the
parameter or the argument is not a plain name), every local name gets a prefix of its own (it
cannot meet a name of the sub-step or of another inlined body), ``self`` is the block, the module
globals the body reads are bound once by name (their values when the simulator is built), and
``return e`` becomes ``target = e`` followed by leaving the body (``while True: ... break`` unless
the only ``return`` is the last statement). The same operations run in the same order, so results
are bit-identical to the calls (tested on every shipped scenario); anything else keeps its call.
``Simulator(..., inline=False)`` turns it off, for stepping through a block in a debugger.
"""

from __future__ import annotations

import ast
import builtins
import inspect
import textwrap
import types

_REJECTED = (ast.For, ast.AsyncFor, ast.While, ast.With, ast.AsyncWith, ast.Try, ast.FunctionDef,
             ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda, ast.ListComp, ast.SetComp,
             ast.DictComp, ast.GeneratorExp, ast.Yield, ast.YieldFrom, ast.Await, ast.Global,
             ast.Nonlocal, ast.Import, ast.ImportFrom, ast.Delete, ast.NamedExpr, ast.AnnAssign)
if hasattr(ast, "TryStar"):
    _REJECTED += (ast.TryStar,)
if hasattr(ast, "Match"):
    _REJECTED += (ast.Match,)


MAX_DEPTH = 3
"""Levels of calls inlined inside an inlined body."""

_PURE = (ast.Name, ast.Constant, ast.Attribute, ast.Subscript, ast.BinOp, ast.UnaryOp, ast.Tuple,
         ast.Load, ast.operator, ast.unaryop, ast.Slice)


def _pure(expr: ast.expr) -> bool:
    """No call, comparison or other evaluation with effects in ``expr``: it may be moved."""
    return all(isinstance(n, _PURE) for n in ast.walk(expr))


def _function_def(func: types.FunctionType) -> ast.FunctionDef | None:
    """The parsed ``def`` of ``func`` if it is simple enough and its source is current, else None."""
    code = func.__code__
    if (code.co_freevars or code.co_kwonlyargcount or code.co_flags & (inspect.CO_VARARGS
                                                                      | inspect.CO_VARKEYWORDS)
            or func.__name__ == "<lambda>"):
        return None
    try:
        source = textwrap.dedent(inspect.getsource(func))
        tree = ast.parse(source)
    except (OSError, TypeError, SyntaxError):
        return None
    if len(tree.body) != 1 or not isinstance(tree.body[0], ast.FunctionDef):
        return None
    fdef = tree.body[0]
    if fdef.decorator_list or fdef.args.posonlyargs:
        return None
    for node in ast.walk(fdef):
        if node is not fdef and isinstance(node, _REJECTED):
            return None
    # The file must still hold the code that runs: recompile it and compare the bytecode.
    compiled = compile(tree, code.co_filename, "exec")
    fresh = next((c for c in compiled.co_consts if isinstance(c, types.CodeType)), None)
    if fresh is None or (fresh.co_code, fresh.co_consts, fresh.co_names, fresh.co_varnames) != (
            code.co_code, code.co_consts, code.co_names, code.co_varnames):
        return None
    return fdef


def _stored_names(body) -> set[str]:
    names = set()
    for stmt in body:
        for node in ast.walk(stmt):
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                names.add(node.id)
    return names


class _Rename(ast.NodeTransformer):
    def __init__(self, mapping: dict[str, ast.expr]):
        self.mapping = mapping

    def visit_Name(self, node: ast.Name):
        new = self.mapping.get(node.id)
        if new is None:
            return node
        if isinstance(new, ast.Name):
            return ast.copy_location(ast.Name(id=new.id, ctx=node.ctx), node)
        return ast.copy_location(new, node)     # a constant (only ever loaded)


class _Returns(ast.NodeTransformer):
    """``return e`` -> ``target = e; break`` (``break`` left out when ``leave`` is False)."""

    def __init__(self, target: str, leave: bool):
        self.target, self.leave = target, leave

    def visit_Return(self, node: ast.Return):
        value = node.value if node.value is not None else ast.Constant(None)
        out = [ast.Assign(targets=[ast.parse(self.target, mode="eval").body], value=value,
                          lineno=node.lineno)]
        if self.leave:
            out.append(ast.Break())
        return out


class Inliner:
    """Writes calls of block methods into generated code; collects the names the code needs.

    ``namespace`` is the dict the generated code will run in: :meth:`call` adds to it the objects
    an inlined body refers to (its ``self``, the globals it reads) under prefixed names.
    """

    def __init__(self, namespace: dict, enabled: bool = True):
        self.namespace = namespace
        self.enabled = enabled
        self.count = 0          # bodies inlined
        self._defs: dict[types.FunctionType, ast.FunctionDef | None] = {}

    def _parsed(self, func):
        if func not in self._defs:
            self._defs[func] = _function_def(func)
        return self._defs[func]

    def call(self, ref: str, method, args: list[str], target: str, indent: str,
             depth: int = 0) -> list[str]:
        """Lines that compute ``target = method(*args)``; ``ref`` names ``method`` in the namespace.

        ``method`` is a bound method or a function; ``args`` are source expressions without side
        effects (names, arithmetic, subscripts, tuple displays), each evaluated once, in order, as
        a call would, or not at all when the body does not use that parameter. Inside the body, a
        statement ``t = f(...)`` or ``return f(...)`` whose ``f`` is an attribute of ``self`` or a
        module global, called with such arguments, is inlined in turn (to ``MAX_DEPTH`` levels).
        """
        fallback = [f"{indent}{target} = {ref}({', '.join(args)})"]
        if not self.enabled or depth > MAX_DEPTH:
            return fallback
        if isinstance(method, types.MethodType) and isinstance(method.__func__, types.FunctionType):
            func, bound = method.__func__, (method.__self__,)
        elif isinstance(method, types.FunctionType):
            func, bound = method, ()
        else:
            return fallback
        fdef = self._parsed(func)
        if fdef is None:
            return fallback
        params = [a.arg for a in fdef.args.args]
        if len(params) != len(bound) + len(args):
            return fallback
        prefix = f"_i{self.count + 1}_"
        body = fdef.body
        if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            body = body[1:]                                    # the docstring
        stored = _stored_names(body)
        loaded = {n.id for s in body for n in ast.walk(s)
                  if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
        mapping: dict[str, ast.expr] = {}
        lines: list[str] = []
        for name, value in zip(params, bound + tuple(args)):
            if not isinstance(value, str):                     # self: bound once in the namespace
                if name in stored:
                    return fallback
                mapping[name] = ast.Name(id=self._bind(prefix + name, value))
            elif name not in stored and name not in loaded:    # unused (arguments have no
                continue                                       # side effects: not evaluated)
            elif name not in stored and value.isidentifier():  # a plain name (or None): as is
                mapping[name] = ast.parse(value, mode="eval").body
            else:                                              # evaluated once, into a local
                mapping[name] = ast.Name(id=prefix + name)
                lines.append(f"{indent}{prefix}{name} = {value}")
        for name in stored - set(params):
            mapping[name] = ast.Name(id=prefix + name)
        module_globals = func.__globals__
        for node in body:
            for sub in ast.walk(node):
                if (isinstance(sub, ast.Name) and sub.id not in mapping
                        and isinstance(sub.ctx, ast.Load)):
                    if sub.id in module_globals:
                        mapping[sub.id] = ast.Name(id=self._bind(f"{prefix}g_{sub.id}",
                                                                 module_globals[sub.id]))
                    elif not hasattr(builtins, sub.id):
                        return fallback                        # would raise NameError: keep it so
        self.count += 1
        renamed = [_Rename(mapping).visit(ast.parse(ast.unparse(s)).body[0]) for s in body]
        returns = sum(isinstance(n, ast.Return) for s in renamed for n in ast.walk(s))
        simple = returns == 1 and isinstance(renamed[-1], ast.Return)
        inner = indent if simple else indent + "    "
        out = []
        for s in renamed:
            nested = self._nested_call(s, target, inner, depth)
            if nested is not None:
                out += nested
                if isinstance(s, ast.Return) and not simple:
                    out.append(f"{inner}break")
                continue
            new = _Returns(target, leave=not simple).visit(s)
            new = new if isinstance(new, list) else [new]
            text = ast.unparse(ast.fix_missing_locations(ast.Module(body=new, type_ignores=[])))
            out += [inner + line for line in text.splitlines()]
        if simple:
            return lines + out
        return lines + [f"{indent}while True:"] + out + [f"{inner}{target} = None", f"{inner}break"]

    def _nested_call(self, stmt, target: str, indent: str, depth: int) -> list[str] | None:
        """``t = f(args)`` / ``return f(args)`` at the top of a body, inlined; else None."""
        if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1:
            call, into = stmt.value, ast.unparse(stmt.targets[0])
        elif isinstance(stmt, ast.Return) and stmt.value is not None:
            call, into = stmt.value, target
        else:
            return None
        if not isinstance(call, ast.Call) or call.keywords or not all(map(_pure, call.args)):
            return None
        method = self._resolve(call.func)
        if method is None:
            return None
        lines = self.call(ast.unparse(call.func), method, [ast.unparse(a) for a in call.args],
                          into, indent, depth + 1)
        return lines

    def _resolve(self, func: ast.expr):
        """The object ``func`` (a bound name, then attributes) stands for now, or None."""
        attrs = []
        while isinstance(func, ast.Attribute):
            attrs.append(func.attr)
            func = func.value
        if not isinstance(func, ast.Name) or func.id not in self.namespace:
            return None
        obj = self.namespace[func.id]
        try:
            for a in reversed(attrs):
                obj = getattr(obj, a)
        except AttributeError:
            return None
        return obj if isinstance(obj, (types.MethodType, types.FunctionType)) else None

    def _bind(self, name: str, value) -> str:
        self.namespace[name] = value
        return name
