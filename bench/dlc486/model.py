#!/usr/bin/env python3
"""model.py -- cycle model of a Cyrix Cx486DLC-33 for an i386 binary.

usage: model.py CALLGRIND_OUT BINARY TSV [MHZ]

Joins callgrind's per-instruction execution counts (--dump-instr=yes
--collect-jumps=yes: every instruction address, taken counts of conditional
jumps, REP iterations counted one per iteration) with `objdump -d` of the
same binary, classifies each instruction into a row of TSV
(bench/dlc486/dlc486_cycles.tsv), sums the Cx486DLC clocks and adds a memory
penalty.  Prints key=value lines (read by run.sh) and a table by class.

Memory assumption (stated in the output): the DLC's 1 KB unified
write-through cache hits ~65% (Cyrix data sheet figure quoted in doc/TIMING.txt);
a miss costs one bus cycle of 2 clocks + 1 wait state = 3 clocks.  Loads
pay 0.35 * 3 clocks; stores are write-through, each a 3-clock bus cycle, of
which 1 clock is assumed hidden behind execution (2 extra); code fetch is
not charged separately (the 16-byte prefetch queue overlaps it), which makes
the memory figure a lower-middle estimate.
"""
import re
import subprocess
import sys
from collections import defaultdict

HIT = 0.65
MISS_CLK = 3.0
STORE_CLK = 2.0


def parse_callgrind(path):
    """Self Ir per address and taken counts per conditional-jump address."""
    ir = defaultdict(int)
    taken = defaultdict(int)
    pos = 0
    skip_next = False       # the cost line after calls= is inclusive

    def subpos(tok, base):
        if tok == '*':
            return base
        if tok[0] in '+-':
            return base + int(tok, 0)
        return int(tok, 0)

    with open(path) as f:
        for line in f:
            if not line or line[0] == '#' or line == '\n':
                continue
            c = line[0]
            if c.isdigit() or c in '+-*':
                t = line.split()
                pos = subpos(t[0], pos)
                if skip_next:
                    skip_next = False
                    continue
                if len(t) >= 3:
                    ir[pos] += int(t[2])
                continue
            if line.startswith('calls='):
                skip_next = True
            elif line.startswith('jcnd='):
                # jcnd=TAKEN/EXECUTED target; the next line ("* 0") is the
                # jump's own position
                n = int(re.match(r'jcnd=(\d+)/', line).group(1))
                t = next(f).split()
                pos = subpos(t[0], pos)
                taken[pos] += n
    return ir, taken


def parse_objdump(binary, addrs):
    """Instruction text (mnemonic, operands) for each executed address."""
    out = subprocess.run(['objdump', '-d', '--no-show-raw-insn', binary],
                         capture_output=True, text=True, check=True).stdout
    ins = {}
    func = {}
    cur = '?'
    for line in out.splitlines():
        m = re.match(r'^([0-9a-f]+) <(.*)>:$', line)
        if m:
            cur = m.group(2)
            continue
        m = re.match(r'^\s*([0-9a-f]+):\s+(.*)$', line)
        if not m:
            continue
        a = int(m.group(1), 16)
        if a not in addrs:
            continue
        text = m.group(2).split('#')[0].strip()
        ins[a] = text
        func[a] = cur
    return ins, func


REG = re.compile(r'^%[a-z0-9]+$')


def kind(op):
    if op.startswith('$'):
        return 'i'
    if REG.match(op):
        return 'r'
    return 'm'


def split_ops(s):
    ops, depth, cur = [], 0, ''
    for ch in s:
        if ch == '(':
            depth += 1
        elif ch == ')':
            depth -= 1
        if ch == ',' and depth == 0:
            ops.append(cur.strip())
            cur = ''
        else:
            cur += ch
    if cur.strip():
        ops.append(cur.strip())
    return ops


ALU = {'add', 'sub', 'and', 'or', 'xor', 'adc', 'sbb'}
SHIFT = {'shl', 'sal', 'shr', 'sar', 'rol', 'ror', 'rcl', 'rcr'}
BASES = ALU | SHIFT | {'mov', 'cmp', 'test', 'inc', 'dec', 'neg', 'not', 'lea',
                       'shld', 'shrd', 'imul', 'mul', 'idiv', 'div', 'push',
                       'pop', 'xchg'}


def norm(mn):
    """Mnemonic without objdump's size suffix (addl -> add, imul stays)."""
    if mn in BASES:
        return mn
    if mn[-1:] in ('b', 'w', 'l', 'q') and mn[:-1] in BASES:
        return mn[:-1]
    return mn


def classify(text):
    """TSV key, number of data loads, number of data stores."""
    w = text.split(None, 1)
    mn = w[0]
    rest = w[1] if len(w) > 1 else ''
    rep = False
    while mn in ('rep', 'repz', 'repe', 'repnz', 'repne', 'lock', 'data16',
                 'addr16', 'cs', 'ds', 'es', 'ss', 'fs', 'gs'):
        if mn.startswith('rep'):
            rep = True
        w = rest.split(None, 1)
        mn = w[0] if w else 'nop'
        rest = w[1] if len(w) > 1 else ''
    ops = split_ops(rest)
    k = [kind(o) for o in ops]
    base = norm(mn)
    nm = sum(1 for x in k if x == 'm')
    if mn.startswith('stos'):
        return ('rep_stos' if rep else 'stos'), 0, 1
    if mn.startswith('movs') and '(%esi)' in rest and '(%edi)' in rest:
        return ('rep_movs' if rep else 'movs'), 1, 1
    if mn.startswith(('lods', 'scas', 'cmps')):
        return 'other', 1, 0
    if mn.startswith(('movz', 'movs')) and len(ops) == 2:
        if k[0] == 'm':
            return 'movx:r,m', 1, 0
        return ('movzx:r,r' if mn.startswith('movz') else 'movsx:r,r'), 0, 0
    if base == 'mov' and len(ops) == 2:
        s, d = k
        if d == 'm':
            return ('mov:m,i' if s == 'i' else 'mov:m,r'), 0, 1
        if s == 'm':
            return 'mov:r,m', 1, 0
        return ('mov:r,i' if s == 'i' else 'mov:r,r'), 0, 0
    for fam, key in ((ALU, 'alu'), ({'cmp'}, 'cmp'), ({'test'}, 'test')):
        if base in fam and len(ops) == 2:
            s, d = k
            if d == 'm':
                return key + (':m,i' if s == 'i' else ':m,r'), 1, (1 if key == 'alu' else 0)
            if s == 'm':
                return key + ':r,m', 1, 0
            return key + (':r,i' if s == 'i' else ':r,r'), 0, 0
    if base in ('inc', 'dec'):
        return ('incdec:m', 1, 1) if nm else ('incdec:r', 0, 0)
    if base in ('neg', 'not'):
        return ('neg:m', 1, 1) if nm else ('neg:r', 0, 0)
    if base == 'lea':
        return 'lea', 0, 0
    if base in SHIFT:
        if nm:
            return 'shift:m', 1, 1
        if len(ops) == 1:
            return 'shift:r,1', 0, 0
        if ops[0] == '%cl':
            return 'shift:r,cl', 0, 0
        return 'shift:r,i', 0, 0
    if base in ('shld', 'shrd'):
        if nm:
            return 'shld:m', 1, 1
        return ('shld:r,r,cl' if ops[0] == '%cl' else 'shld:r,r,i'), 0, 0
    if base == 'imul':
        if len(ops) == 1:
            return ('imul1:m', 1, 0) if nm else ('imul1:r', 0, 0)
        if len(ops) == 2:
            return ('imul2:r,m', 1, 0) if nm else ('imul2:r,r', 0, 0)
        return ('imul3:r,m,i', 1, 0) if nm else ('imul3:r,r,i', 0, 0)
    if base in ('mul', 'idiv', 'div'):
        return (base + ':m', 1, 0) if nm else (base + ':r', 0, 0)
    if mn in ('cltd', 'cwtd', 'cdq', 'cwd'):
        return 'cdq', 0, 0
    if mn in ('cwtl', 'cbtw', 'cwde', 'cbw'):
        return 'cwde', 0, 0
    if base == 'push':
        if k and k[0] == 'm':
            return 'push:m', 1, 1
        return ('push:i' if k and k[0] == 'i' else 'push:r'), 0, 1
    if base == 'pop':
        return ('pop:m', 1, 1) if nm else ('pop:r', 1, 0)
    if base == 'xchg':
        if ops and ops[0] == ops[-1]:
            return 'nop', 0, 0
        return ('xchg:r,m', 1, 1) if nm else ('xchg:r,r', 0, 0)
    if mn.startswith('call'):
        if rest.startswith('*'):
            return ('call:m', 2, 1) if '(' in rest or '0x' in rest and '%' not in rest else ('call:r', 0, 1)
        return 'call:rel', 0, 1
    if mn.startswith('ret'):
        return 'ret', 1, 0
    if mn.startswith('jmp'):
        return ('jmp:r', 0, 0) if rest.startswith('*') else ('jmp:rel', 0, 0)
    if mn.startswith('loop'):
        return 'loop', 0, 0
    if mn.startswith('j'):
        return 'jcc', 0, 0
    if mn.startswith('set'):
        return ('setcc:m', 0, 1) if nm else ('setcc:r', 0, 0)
    if mn == 'leave':
        return 'leave', 1, 0
    if mn.startswith('nop') or mn == 'xchg':
        return 'nop', 0, 0
    return 'other', nm, 0


def load_tsv(path):
    clk = {}
    with open(path) as f:
        head = f.readline().rstrip('\n').split('\t')
        col = head.index('Cx486DLC')
        for line in f:
            t = line.rstrip('\n').split('\t')
            if len(t) > col:
                clk[t[0]] = t[col]
    return clk


def clocks(spec, n_iter, n_exec):
    """Clock count of a TSV cell: 'a', 'a-b' (average), 'a+bn' (REP)."""
    m = re.match(r'^(\d+)\+(\d+)n$', spec)
    if m:
        return int(m.group(1)) * n_exec + int(m.group(2)) * n_iter
    m = re.match(r'^(\d+)-(\d+)$', spec)
    if m:
        return (int(m.group(1)) + int(m.group(2))) / 2.0 * n_iter
    return float(spec) * n_iter


def main():
    cg, binary, tsv = sys.argv[1:4]
    mhz = float(sys.argv[4]) if len(sys.argv) > 4 else 33.333
    ir, taken = parse_callgrind(cg)
    ins, func = parse_objdump(binary, set(ir))
    clk = load_tsv(tsv)
    by = defaultdict(lambda: [0, 0.0])
    loads = stores = 0
    unknown = 0
    addrs = sorted(ir)
    prev_exec = {}
    for i, a in enumerate(addrs):
        if i > 0:
            prev_exec[a] = ir[addrs[i - 1]]
    total_ir = 0
    for a in addrs:
        n = ir[a]
        if n == 0:
            continue
        total_ir += n
        text = ins.get(a)
        if text is None:
            unknown += n
            key, ld, st = 'other', 0, 0
        else:
            key, ld, st = classify(text)
        if key == 'jcc':
            t = min(taken.get(a, 0), n)
            by['jcc:t'][0] += t
            by['jcc:t'][1] += clocks(clk['jcc:t'], t, t)
            by['jcc:nt'][0] += n - t
            by['jcc:nt'][1] += clocks(clk['jcc:nt'], n - t, n - t)
            continue
        if key.startswith('rep_'):
            # executions of the REP = those of the instruction before it
            ex = min(prev_exec.get(a, n), n)
            by[key][0] += n
            by[key][1] += clocks(clk[key], n, ex)
            loads += n * ld
            stores += n * st
            continue
        spec = clk.get(key, clk['other'])
        by[key][0] += n
        by[key][1] += clocks(spec, n, n)
        loads += n * ld
        stores += n * st
    base = sum(v[1] for v in by.values())
    mem = loads * (1 - HIT) * MISS_CLK + stores * STORE_CLK
    print('instructions=%d' % total_ir)
    print('unmapped=%d' % unknown)
    print('clocks_core=%.0f' % base)
    print('clocks_mem=%.0f' % mem)
    print('loads=%d' % loads)
    print('stores=%d' % stores)
    print('mhz=%.3f' % mhz)
    print('sec_core=%.3f' % (base / (mhz * 1e6)))
    print('sec_mem=%.3f' % ((base + mem) / (mhz * 1e6)))
    print('cpi=%.3f' % ((base + mem) / max(total_ir, 1)))
    print('# class\tinstructions\tDLC clocks (cache hits)')
    for key, (n, c) in sorted(by.items(), key=lambda kv: -kv[1][1]):
        print('# %-12s\t%12d\t%14.0f' % (key, n, c))


if __name__ == '__main__':
    main()
