#!/usr/bin/env python3
# Why the CRC-8 of SPEC.md §2.2 is polynomial 0x1D and covers at most 30 bytes: for every CRC-8
# polynomial, the longest data length (bits) with Hamming distance >= 3 and >= 4 (syndrome test).
def synd(poly, n):
    s=[]; r=1
    for i in range(n):
        s.append(r); r <<= 1
        if r & 0x100: r ^= 0x100 | poly
    return s
res=[]
for poly in range(1,256,2):
    n_max=300
    s=synd(poly,n_max)
    # HD>=3 : distinct non-zero syndromes for positions 0..n-1
    seen=set(); hd3=0
    for i,v in enumerate(s):
        if v==0 or v in seen: break
        seen.add(v); hd3=i+1
    # HD>=4: no a^b^c == 0 among positions < n (and hd3)
    hd4=0; pos=[]; sset={}
    for i in range(hd3):
        v=s[i]; bad=False
        for j in range(i):
            if (v ^ s[j]) in sset and sset[v ^ s[j]]!=j: bad=True;break
        if bad: break
        sset[v]=i; hd4=i+1
    res.append((hd4-8 if hd4>8 else 0, hd3-8, poly))
res.sort(reverse=True)
for r in res[:6]: print("HD4 data bits %d  HD3 data bits %d  poly 0x%02X"%r)
print(sorted(res,key=lambda r:(-r[1],-r[0]))[:6])
for p in (0x07,0x2F,0x1D,0x31,0x9B,0xD5,0x4D):
    print([r for r in res if r[2]==p])
