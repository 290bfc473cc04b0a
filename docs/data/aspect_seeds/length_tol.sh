# the two failed runs again with [run] time_tol = 0 (length_tol stepping) in their .ini; then skein analyze DIR --quiet --no-vtp --fit-below 60 and collect.py
cd "${1:-.}"
for n in sphere_s3_ar2.00 sphere_s2_ar2.20; do /usr/bin/time -f "$n %Uuser" skein run $n.ini -o $n --quiet --force > $n.log 2>&1; skein analyze $n --quiet --no-vtp --fit-below 60 >> $n.log 2>&1; done
