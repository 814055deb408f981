# test/fs.mk -- output safety (issue 11): test/fs.sh, cases A-J (unique
# temporaries, folders and long names, mount points, concurrent runs,
# --dump, signals, view limits).  G and I slow writes with strace and are
# skipped without it; F needs root and mount.
TEST_SCRIPTS += test/fs.sh
