# mk NAME key=value...: demo.ini shortened to t = 60, no frames, with [run] overrides
name=$1; shift
sed -e 's/^t_final = 150/t_final = 60/' -e 's/^frames = true/frames = false/' -e 's/^checkpoint_interval = 50/checkpoint_interval = 1000/' ../../docs/examples/demo.ini > $name.ini
for kv in "$@"; do k=${kv%%=*}; v=${kv#*=}; if grep -q "^$k =" $name.ini; then sed -i "s/^$k = .*/$k = $v/" $name.ini; else sed -i "/^\[run\]/a $k = $v" $name.ini; fi; done
