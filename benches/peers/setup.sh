# Sourced by the peer benchmark scripts (run.sh, derivatives.sh), from the
# repository root: installs Pinocchio (`pin`) and Eigen (`cmeel-eigen`)
# from PyPI into a virtual environment under target/peers and sets
#   work     target/peers (absolute)
#   prefix   the installed headers' prefix (include/, include/eigen3/)
#   version  Pinocchio's version
#   defines  the preprocessor flags Pinocchio's CMake targets would set for
#            its boost::variant of joints
work="$(pwd)/target/peers"
mkdir -p "$work"
if [ ! -x "$work/venv/bin/python" ]; then
    python3 -m venv "$work/venv"
fi
"$work/venv/bin/pip" install --quiet pin cmeel-eigen
prefix=$("$work/venv/bin/python" -c 'import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix"))' 2>/dev/null ||
    "$work/venv/bin/python" -c 'import site; print(site.getsitepackages()[0] + "/cmeel.prefix")')
prefix=$(cd "$prefix" && pwd)
version=$("$work/venv/bin/python" -c 'import pinocchio; print(pinocchio.__version__)')
defines=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
