# test/golden.mk -- golden images (test/golden.sh); make golden rewrites them.
TEST_SCRIPTS += test/golden.sh
.PHONY: golden
golden: zbem
	sh test/golden.sh --update
