"""Advice in terms of command-line flags, from the library's error codes.

The library's errors say what is wrong and carry a ``code`` (and data); only the command line
knows its flags, so only it turns a code into "--step 15", "--refine off" or "--edge 12".
"""
