<?xml version="1.0" encoding="utf-8"?>
<trajectorys xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <trajectory uidWell="J-1" uidWellbore="J-1-OH" uid="J-1-DEF">
    <nameWell>J-1</nameWell>
    <nameWellbore>J-1 original hole</nameWellbore>
    <name>Definitive survey</name>
    <aziRef>true north</aziRef>
    <trajectoryStation uid="1"><typeTrajStation>tie in point</typeTrajStation><md uom="ft">0.0</md><tvd uom="ft">0.00</tvd><incl uom="dega">0.00</incl><azi uom="dega">0.00</azi></trajectoryStation>
    <trajectoryStation uid="2"><typeTrajStation>MWD</typeTrajStation><md uom="ft">500.0</md><tvd uom="ft">500.00</tvd><incl uom="dega">0.00</incl><azi uom="dega">0.00</azi></trajectoryStation>
    <trajectoryStation uid="3"><typeTrajStation>MWD</typeTrajStation><md uom="ft">1000.0</md><tvd uom="ft">1000.00</tvd><incl uom="dega">0.00</incl><azi uom="dega">0.00</azi></trajectoryStation>
    <trajectoryStation uid="4"><typeTrajStation>MWD</typeTrajStation><md uom="ft">1500.0</md><tvd uom="ft">1500.00</tvd><incl uom="dega">0.00</incl><azi uom="dega">0.00</azi></trajectoryStation>
    <trajectoryStation uid="5"><typeTrajStation>MWD</typeTrajStation><md uom="ft">2000.0</md><tvd uom="ft">2000.00</tvd><incl uom="dega">0.00</incl><azi uom="dega">0.00</azi></trajectoryStation>
    <trajectoryStation uid="6"><typeTrajStation>MWD</typeTrajStation><md uom="ft">2250.0</md><tvd uom="ft">2249.29</tvd><incl uom="dega">7.50</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="7"><typeTrajStation>MWD</typeTrajStation><md uom="ft">2500.0</md><tvd uom="ft">2494.31</tvd><incl uom="dega">15.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="8"><typeTrajStation>MWD</typeTrajStation><md uom="ft">2750.0</md><tvd uom="ft">2730.87</tvd><incl uom="dega">22.50</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="9"><typeTrajStation>MWD</typeTrajStation><md uom="ft">3000.0</md><tvd uom="ft">2954.93</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="10"><typeTrajStation>MWD</typeTrajStation><md uom="ft">3500.0</md><tvd uom="ft">3387.94</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="11"><typeTrajStation>MWD</typeTrajStation><md uom="ft">4000.0</md><tvd uom="ft">3820.96</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="12"><typeTrajStation>MWD</typeTrajStation><md uom="ft">4500.0</md><tvd uom="ft">4253.97</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="13"><typeTrajStation>MWD</typeTrajStation><md uom="ft">5000.0</md><tvd uom="ft">4686.98</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="14"><typeTrajStation>MWD</typeTrajStation><md uom="ft">5500.0</md><tvd uom="ft">5119.99</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="15"><typeTrajStation>MWD</typeTrajStation><md uom="ft">6000.0</md><tvd uom="ft">5553.01</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="16"><typeTrajStation>MWD</typeTrajStation><md uom="ft">6500.0</md><tvd uom="ft">5986.02</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="17"><typeTrajStation>MWD</typeTrajStation><md uom="ft">7000.0</md><tvd uom="ft">6419.03</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="18"><typeTrajStation>MWD</typeTrajStation><md uom="ft">7500.0</md><tvd uom="ft">6852.04</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="19"><typeTrajStation>MWD</typeTrajStation><md uom="ft">8000.0</md><tvd uom="ft">7285.06</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="20"><typeTrajStation>MWD</typeTrajStation><md uom="ft">8500.0</md><tvd uom="ft">7718.07</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="21"><typeTrajStation>MWD</typeTrajStation><md uom="ft">9000.0</md><tvd uom="ft">8151.08</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
    <trajectoryStation uid="22"><typeTrajStation>MWD</typeTrajStation><md uom="ft">9100.0</md><tvd uom="ft">8237.68</tvd><incl uom="dega">30.00</incl><azi uom="dega">135.00</azi></trajectoryStation>
  </trajectory>
</trajectorys>
