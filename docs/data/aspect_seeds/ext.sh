# AR 1.2 continued from t = 1500 to 4500 (t_final raised in each run's .ini, --resume), in a copy of the
# three AR 1.2 run directories and their .ini/.skc; then skein analyze DIR --quiet --no-vtp --fit-below 60
cd "${1:-.}"

for s in 1 2 3; do /usr/bin/time -f "s$s %Uuser %eelapsed" skein run sphere_s${s}_ar1.20.ini -o sphere_s${s}_ar1.20 --resume --quiet; done
