import csv,glob,statistics as st,sys
root=sys.argv[1]
def q(rows,a,b):
    # mass rate between time_since_opening a and b (M sampled every 10 ms)
    pa=min(rows,key=lambda r:abs(r[0]-a)); pb=min(rows,key=lambda r:abs(r[0]-b))
    return (pb[1]-pa[1])/(pb[0]-pa[0])
for y in ["3e9","3e8","3e7","3e6"]:
    early=[];late=[]
    for d in sorted(glob.glob(f"{root}/runs/Y={y}_k=25*")):
        rows=[(float(r['time_since_opening_s']),float(r['discharged_mass_kg'])) for r in csv.DictReader(open(d+"/discharge.csv"))]
        early.append(q(rows,0.3,2.0)); late.append(q(rows,2.0,20.0))
    f=lambda v: f"{st.mean(v):.5f} (sd {st.stdev(v):.5f})"
    print(y, "0.3-2.0 s:", f(early), " 2-20 s:", f(late), " ratio early/late %.3f"%(st.mean(early)/st.mean(late)))
