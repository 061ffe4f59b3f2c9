"""xacro's expression evaluation with its parsing work kept across renderings.

A design sweep renders the xacro once per design, and xacro spends about 40 % of a rendering
lexing the same attribute texts and compiling the same ``${...}`` expressions again: the texts
come from the one xacro file, only the symbols' values change. :func:`reused_parsing` swaps in,
for the duration of a rendering, versions of ``xacro.eval_text`` and ``xacro.safe_eval`` that
keep the token list of each text and the code object of each expression; the evaluation itself
(against the symbols of that rendering) is xacro's, in the same order, so the document is the
same (tested byte for byte against plain xacro).

Only xacro's module-level functions are replaced, and only while the ``with`` block runs; a
xacro without the expected internals (another major version) is used unchanged.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import lru_cache
from types import CodeType

import xacro

_CACHE_SIZE = 8192
"""Entries kept per cache. One rendering of the robot lexes about 400 distinct texts and
compiles about 120 expressions; macro arguments hold design-dependent numbers, so the caches are
bounded rather than grown per design."""

_ORIGINAL_EVAL_TEXT: Callable = xacro.eval_text
_ORIGINAL_SAFE_EVAL: Callable = xacro.safe_eval
_SUPPORTED = all(hasattr(xacro, name) for name in ("QuickLexer", "LEXER", "XacroException", "eval_extension"))

if _SUPPORTED:
    _LEXER = xacro.QuickLexer(xacro.LEXER)
    _EXPR, _EXTENSION, _TEXT, _DOLLAR_DOLLAR_BRACE = (
        _LEXER.EXPR,
        _LEXER.EXTENSION,
        _LEXER.TEXT,
        _LEXER.DOLLAR_DOLLAR_BRACE,
    )


@lru_cache(maxsize=_CACHE_SIZE)
def _tokens(text: str) -> tuple[tuple[int, str], ...]:
    """Xacro's tokens of ``text`` (raises xacro's exception for a text it cannot lex)."""
    lex = xacro.QuickLexer(_LEXER)
    lex.lex(text)
    tokens = []
    while lex.peek():
        tokens.append(lex.next())
    return tuple(tokens)


@lru_cache(maxsize=_CACHE_SIZE)
def _compiled(expr: str) -> tuple[CodeType, tuple[str, ...]]:
    """The code of an expression and its invalid (dunder) names, as ``xacro.safe_eval`` finds them."""
    code = compile(expr.strip(), "<expression>", "eval")
    return code, tuple(n for n in code.co_names if n.startswith("__"))


def _safe_eval(expr: str, globals: dict, locals: dict | None = None) -> object:
    """``xacro.safe_eval`` with the compiled code reused."""
    code, invalid_names = _compiled(expr)
    if invalid_names:
        raise xacro.XacroException("Use of invalid name(s): ", ", ".join(invalid_names))
    globals.update(__builtins__={})  # as xacro: no builtins in expressions
    return eval(code, globals, locals)


def _eval_text(text: str, symbols: dict) -> object:
    """``xacro.eval_text`` with the tokens of each text reused (same results, same order)."""
    try:
        tokens = _tokens(text)
    except xacro.XacroException:
        # xacro raises while lexing, after evaluating the tokens before the bad one: let it
        # do exactly that, so the error is the one plain xacro gives.
        return _ORIGINAL_EVAL_TEXT(text, symbols)
    results = []
    for kind, value in tokens:
        if kind == _EXPR:
            inner = value[2:-1]
            try:
                results.append(xacro.safe_eval(_eval_text(inner, symbols), symbols))
            except Exception as e:
                raise xacro.XacroException(
                    exc=e, suffix=os.linesep + f"when evaluating expression '{inner}'"
                ) from e
        elif kind == _EXTENSION:
            results.append(xacro.eval_extension(f"$({_eval_text(value[2:-1], symbols)})"))
        elif kind == _TEXT:
            results.append(value)
        elif kind == _DOLLAR_DOLLAR_BRACE:
            results.append(value[1:])
    # as xacro: a single element keeps its type, several are joined as text
    if len(results) == 1:
        return results[0]
    return "".join(map(str, results))


@contextmanager
def reused_parsing() -> Iterator[None]:
    """Within the block, xacro reuses the tokens and code of texts and expressions it has seen.

    Not thread-safe, like xacro itself (module-level state such as ``xacro.root_dir``).
    """
    if not _SUPPORTED:
        yield
        return
    xacro.eval_text, xacro.safe_eval = _eval_text, _safe_eval
    try:
        yield
    finally:
        xacro.eval_text, xacro.safe_eval = _ORIGINAL_EVAL_TEXT, _ORIGINAL_SAFE_EVAL


__all__ = ["reused_parsing"]
