# The Python module (docs/python.md): the compiled part _nauplius and the pure-Python package
# around it, assembled in <build>/python/nauplius so tests import it from the build tree, and
# installed into Debian's python3 (NAUPLIUS_PYTHON_INSTALL_DIR).
add_subdirectory(python)
