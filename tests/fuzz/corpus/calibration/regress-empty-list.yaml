%YAML:1.= NIR)
M1: !!opena: []
D1: !!op(nc