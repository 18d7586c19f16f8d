<?xml version="1.0" ?>
<System openmmVersion="7.7" type="System" version="1">
	<PeriodicBoxVectors>
		<A x="2" y="0" z="0"/>
		<B x="0" y="2" z="0"/>
		<C x="0" y="0" z="2"/>
	</PeriodicBoxVectors>
	<Particles>
		<Particle mass="1"/>
		<Particle mass="1"/>
		<Particle mass="1"/>
		<Particle mass="1"/>
		<Particle mass="1"/>
		<Particle mass="1"/>
	</Particles>
	<Constraints/>
	<Forces>
		<Force cutoff=".8" forceGroup="0" includeSelfDensity="0" method="2" name="CustomDensityForce" type="CustomDensityForce" version="1">
			<EmbeddingFunctions>
				<Setting expression="a*rho^2" type="0"/>
				<Setting expression="-sqrt(rho+1)" type="1"/>
			</EmbeddingFunctions>
			<DensityFunctions>
				<Setting expression="tab(r)" typeI="-1" typeJ="-1"/>
				<Setting expression="2*lucy3d(r,0.8)" typeI="1" typeJ="0"/>
			</DensityFunctions>
			<PairFunctions>
				<Setting expression="step(0.5-r)*(0.5-r)^2" typeI="-1" typeJ="-1"/>
				<Setting expression="disc(floor(r*4))" typeI="0" typeJ="1"/>
			</PairFunctions>
			<GlobalParameters>
				<Parameter default=".3" name="a"/>
			</GlobalParameters>
			<EnergyParameterDerivatives>
				<Parameter name="a"/>
			</EnergyParameterDerivatives>
			<Functions>
				<Function max=".8" min="0" name="tab" periodic="0" type="Continuous1DFunction" version="2">
					<Values>
						<Value v="1"/>
						<Value v=".6"/>
						<Value v=".3"/>
						<Value v=".1"/>
						<Value v="0"/>
					</Values>
				</Function>
				<Function name="disc" type="Discrete1DFunction" version="1">
					<Values>
						<Value v="1"/>
						<Value v="2"/>
						<Value v="3"/>
						<Value v="4"/>
						<Value v="5"/>
					</Values>
				</Function>
			</Functions>
			<Particles>
				<Particle m="1" type="0"/>
				<Particle m="1.25" type="1"/>
				<Particle m="1.5" type="0"/>
				<Particle m="1.75" type="1"/>
				<Particle m="2" type="0"/>
				<Particle m="2.25" type="1"/>
			</Particles>
		</Force>
	</Forces>
</System>
