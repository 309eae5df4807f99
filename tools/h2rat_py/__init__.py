"""Python side of h2rat: the reminder tokenizer and vocabulary helpers shared with the C++ engine.

Import with tools/ on sys.path:  sys.path.insert(0, "tools"); from h2rat_py import text
"""
