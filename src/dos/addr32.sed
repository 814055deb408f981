# addr32.sed -- gcc -m16 output (.code16gcc): operand-less string
# instructions (movsb, rep movsl, stosb, ...) would be assembled with
# 16-bit SI/DI/CX and corrupt copies above 64 KB.  Prefix them with addr32
# so that they use ESI/EDI/ECX.  (Lines already prefixed are left alone.)
/addr32/b
s/^\([[:space:]]*\)\(\(rep\|repe\|repz\|repne\|repnz\)[[:space:]]\+\)\?\(movs\|stos\|lods\|cmps\|scas\|ins\|outs\)[bwlq]\?[[:space:]]*\(#.*\)\?$/\1addr32 &/
s/^\([[:space:]]*\)addr32 [[:space:]]*/\1addr32 /
