# Demo (docs/examples/demo.ini shortened to t = 60) under several steppings: elastic energy
# per output row, steps and rejections. Inputs: the series.csv files copied next to this
# script (demo60_<name>.csv), made by
#   sh mk_demo60.sh NAME key=value...   (in a directory two levels below the repository)
#   skein run NAME.ini -o NAME.out -t 1 --quiet
# usage: python3 table.py
import csv, glob, os
here = os.path.dirname(os.path.abspath(__file__))
for path in sorted(glob.glob(os.path.join(here, 'demo60_*.csv'))):
    rows = list(csv.DictReader(open(path)))
    name = os.path.basename(path)[7:-4]
    cells = ['t=%g E=%.4g' % (float(r['t']), float(r['energy'])) for r in rows[1:]]
    last = rows[-1]
    print('%-8s steps %4s rejected %3s (time_tol %s)  %s' % (name, last['step'], last['rejected_steps'],
          last.get('time_rejected', '-'), '; '.join(cells)))
